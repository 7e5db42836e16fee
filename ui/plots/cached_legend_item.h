#pragma once
// A plottable's legend entry that measures its text once. QCPPlottableLegendItem lays out its
// name again (QFontMetrics::boundingRect) every time a layout asks for its size, several times
// per replot through the nested layout grids: ~5 % of a replot's instructions. This entry keeps
// the measured text rectangle until its name, font or icon height change, and returns the very
// size QCPPlottableLegendItem::minimumOuterSizeHint computes (same formula, same metrics).
// On the screen it also draws its name from a laid-out QStaticText kept across replots and
// scenes, where QCustomPlot's entry lays the text out twice per replot (to measure it, then to
// draw it); exports and multi-line names take QCustomPlot's own drawing.

class QCPAbstractLegendItem;
class QCPLegend;

namespace fivebar::ui {

/// Replaces each plain QCPPlottableLegendItem of `legend` by a CachedLegendItem of the same
/// plottable in the same cell, with the same fonts, colours, selectability and selection.
/// Cheap when there is nothing to replace (one pass over the items).
void useCachedLegendItems(QCPLegend* legend);

/// Tests: whether `item` is such an entry; its text layouts so far (a replot with nothing
/// changed measures nothing) and the names it drew from a static text (the screen's drawing
/// takes that path); -1 for another entry.
bool isCachedLegendItem(const QCPAbstractLegendItem* item);
int cachedLegendMeasurements(const QCPAbstractLegendItem* item);
int cachedLegendStaticDraws(const QCPAbstractLegendItem* item);

}  // namespace fivebar::ui
