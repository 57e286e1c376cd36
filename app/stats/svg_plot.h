// Hand-written SVG charts for `sortie stats --plots` and `sortie plot` (no plotting dependency):
// grouped histograms (Figure 6.11), grouped bars with error whiskers (Figure 6.10) and time series
// with shaded intervals (a trial's position, estimates and commands). Output is deterministic
// text: the same data always gives the same bytes.
//
// Layout rules (issue 21): legends go below their plot, one row each, inside the figure (never
// cut off at an edge); each value axis carries one unit, so values of different units go in
// different panels; histograms of groups of different sizes show shares, not counts.
#pragma once

#include <string>
#include <vector>

namespace sortie::app {

// Equal-width bins [origin + i w, origin + (i+1) w); the maximum value falls in the last bin.
struct Histogram {
  double origin = 0.0;
  double bin_width = 1.0;
  std::vector<int> counts;
};

// Bins `values` with `bin_width` from `origin` over `bins` bins (values outside are dropped).
Histogram MakeHistogram(const std::vector<double>& values, double origin, double bin_width,
                        int bins);

// A "nice" step (1, 2 or 5 times a power of ten) that splits `span` into about `target` parts.
double NiceStep(double span, int target);

struct HistogramSeries {
  std::string label;
  std::vector<double> values;
};

struct HistogramPanel {
  std::string title;
  std::string x_label;
  std::vector<HistogramSeries> series;  // drawn side by side within each bin
};

// Panels stacked vertically; each panel chooses its own bins over all its series' values. When
// the series of a panel differ in size, bars are each series' share of its values (%), so that
// groups of different sizes compare; otherwise counts.
std::string HistogramFigureSvg(const std::string& title, const std::vector<HistogramPanel>& panels);

struct ErrorBarSeries {
  std::string label;
  std::vector<double> values;  // one per category
  std::vector<double> lows;    // whisker ends, same size as values
  std::vector<double> highs;
};

// One panel of grouped bars: its categories share the panel's value axis and its one unit.
struct ErrorBarPanel {
  std::string title;
  std::string y_label;  // with the unit: "mean absolute error (m)"
  std::vector<std::string> categories;
  std::vector<ErrorBarSeries> series;  // values per category of this panel
};

// Panels side by side, one legend (the series labels of the first panel) below them.
std::string ErrorBarFigureSvg(const std::string& title, const std::vector<ErrorBarPanel>& panels);

// A time series: points (t, v); NaN values break the line.
struct TimeSeriesLine {
  std::string label;
  std::vector<double> t;  // s
  std::vector<double> v;
  bool dashed = false;  // e.g. the reference against the measured value
};

struct TimeSeriesPanel {
  std::string title;
  std::string y_label;  // with the one unit of the panel: "x (m)"
  std::vector<TimeSeriesLine> lines;
};

// An interval of the time axis shaded in every panel (a state the mission was in).
struct TimeBand {
  double start = 0.0, end = 0.0;  // s
  std::string label;              // bands with one label share one colour and one legend row
};

// Panels stacked vertically over one time axis, bands shaded behind the lines; below, the
// lines' legend and the bands' legend.
std::string TimeSeriesFigureSvg(const std::string& title, const std::string& x_label,
                                const std::vector<TimeSeriesPanel>& panels,
                                const std::vector<TimeBand>& bands);

}  // namespace sortie::app
