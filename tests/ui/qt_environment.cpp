// One QApplication for the whole test binary (offscreen), created by a GoogleTest environment;
// gtest_main provides main().
#include <gtest/gtest.h>
#include <QApplication>
#include <QStandardPaths>

#include "ui/studio_app.h"

namespace {

class QtEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
    QStandardPaths::setTestModeEnabled(true);
    app_ = new QApplication(argc_, argv_);
    fivebar::ui::initStudioApplication();
  }
  void TearDown() override {
    delete app_;
    app_ = nullptr;
  }

 private:
  int argc_ = 1;
  char name_[8] = "test_ui";
  char* argv_[2] = {name_, nullptr};
  QApplication* app_ = nullptr;
};

const ::testing::Environment* const kQtEnvironment =
    ::testing::AddGlobalTestEnvironment(new QtEnvironment);

}  // namespace
