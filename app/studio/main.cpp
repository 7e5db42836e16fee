// fivebar-studio [FILE] | fivebar-studio --screenshot out.png [--size WxH] [FILE]
#include "ui/studio_app.h"

int main(int argc, char** argv) {
  return fivebar::ui::runStudio(argc, argv);
}
