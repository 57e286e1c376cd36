#include "app/stats/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string_view>

#include "base/xml_escape.h"

namespace sortie::app {

namespace {

constexpr const char* kPalette[] = {"#4878a8", "#e07b39", "#6aa84f", "#a64d79", "#8e7cc3"};
constexpr double kWidth = 720.0;
constexpr double kMarginLeft = 70.0;
constexpr double kMarginRight = 20.0;
constexpr double kTitleHeight = 36.0;

const char* Colour(std::size_t series) { return kPalette[series % std::size(kPalette)]; }

// Coordinates with two decimals; "-0.00" is written "0.00" so output never depends on rounding
// direction of tiny negatives.
std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", value);
  std::string text = buffer;
  if (text == "-0.00") text = "0.00";
  return text;
}

// A tick label: as few decimals as the step needs.
std::string TickLabel(double value, double step) {
  const int decimals = step >= 1.0 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*f", std::clamp(decimals, 0, 6), value);
  std::string text = buffer;
  if (text.starts_with("-") && std::stod(text) == 0.0) text.erase(0, 1);
  return text;
}

class Svg {
 public:
  Svg(double width, double height) {
    out_ = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + Num(width) + "\" height=\"" +
           Num(height) + "\" viewBox=\"0 0 " + Num(width) + " " + Num(height) +
           "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    Rect(0, 0, width, height, "#ffffff", "background");
  }
  void Rect(double x, double y, double w, double h, const char* fill, const char* css_class) {
    out_ += "<rect class=\"" + std::string(css_class) + "\" x=\"" + Num(x) + "\" y=\"" + Num(y) +
            "\" width=\"" + Num(w) + "\" height=\"" + Num(h) + "\" fill=\"" + fill + "\"/>\n";
  }
  void Line(double x1, double y1, double x2, double y2, const char* stroke = "#000000",
            double width = 1.0) {
    out_ += "<line x1=\"" + Num(x1) + "\" y1=\"" + Num(y1) + "\" x2=\"" + Num(x2) + "\" y2=\"" +
            Num(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" + Num(width) + "\"/>\n";
  }
  void Text(double x, double y, std::string_view text, const char* anchor = "middle",
            double size = 12.0, double rotate = 0.0) {
    out_ += "<text x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" text-anchor=\"" + anchor +
            "\" font-size=\"" + Num(size) + "\"";
    if (rotate != 0.0) {
      out_ += " transform=\"rotate(" + Num(rotate) + " " + Num(x) + " " + Num(y) + ")\"";
    }
    out_ += ">" + XmlEscape(text) + "</text>\n";
  }
  void Path(const std::string& d, const char* stroke, bool dashed) {
    if (d.empty()) return;
    out_ += "<path class=\"line\" d=\"" + d + "\" fill=\"none\" stroke=\"" + stroke +
            "\" stroke-width=\"1.3\"" + (dashed ? " stroke-dasharray=\"5 3\"" : "") + "/>\n";
  }
  std::string Finish() { return out_ + "</svg>\n"; }

 private:
  std::string out_;
};

// A vertical axis from 0 to `top` at x = left, between y_bottom and y_top, with gridlines.
void DrawValueAxis(Svg& svg, double left, double right, double y_bottom, double y_top, double top,
                   double step, std::string_view label) {
  for (double tick = 0.0; tick <= top + step * 1e-6; tick += step) {
    const double y = y_bottom - (y_bottom - y_top) * tick / top;
    svg.Line(left, y, right, y, "#e0e0e0");
    svg.Text(left - 6, y + 4, TickLabel(tick, step), "end");
  }
  svg.Line(left, y_bottom, left, y_top);
  svg.Text(left - 48, (y_bottom + y_top) / 2, label, "middle", 12.0, -90.0);
}

constexpr double kLegendRow = 16.0;

// A generous estimate of the width of `text` at 12 px sans-serif (wide glyphs everywhere), so that
// a figure sized with it never cuts a legend off.
double TextWidth(std::string_view text) { return 7.2 * static_cast<double>(text.size()); }

// One legend row per label from (x, y) down: kLegendRow each.
void DrawLegend(Svg& svg, double x, double y, const std::vector<std::string>& labels) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const double row = y + kLegendRow * static_cast<double>(i);
    svg.Rect(x, row - 9, 10, 10, Colour(i), "legend");
    svg.Text(x + 14, row, labels[i], "start");
  }
}

// The figure width that fits every legend row starting at x = `left`.
double WidthFor(double left, const std::vector<std::string>& labels) {
  double width = kWidth;
  for (const std::string& label : labels) {
    width = std::max(width, left + 14 + TextWidth(label) + kMarginRight);
  }
  return width;
}

// A vertical axis over [low, high] (ticks every `step`) with gridlines.
void DrawRangeAxis(Svg& svg, double left, double right, double y_bottom, double y_top, double low,
                   double high, double step, std::string_view label) {
  for (double tick = std::ceil(low / step - 1e-9) * step; tick <= high + step * 1e-6;
       tick += step) {
    const double y = y_bottom - (y_bottom - y_top) * (tick - low) / (high - low);
    svg.Line(left, y, right, y, "#e0e0e0");
    svg.Text(left - 6, y + 4, TickLabel(tick, step), "end");
  }
  svg.Line(left, y_bottom, left, y_top);
  svg.Text(left - 52, (y_bottom + y_top) / 2, label, "middle", 12.0, -90.0);
}

}  // namespace

Histogram MakeHistogram(const std::vector<double>& values, double origin, double bin_width,
                        int bins) {
  Histogram histogram{origin, bin_width, std::vector<int>(static_cast<std::size_t>(bins), 0)};
  for (const double value : values) {
    if (!std::isfinite(value)) continue;
    auto bin = static_cast<long>(std::floor((value - origin) / bin_width));
    if (bin == bins && value <= origin + bin_width * bins) bin = bins - 1;  // the right edge
    if (bin < 0 || bin >= bins) continue;
    ++histogram.counts[static_cast<std::size_t>(bin)];
  }
  return histogram;
}

double NiceStep(double span, int target) {
  if (!(span > 0.0) || target < 1) return 1.0;
  const double raw = span / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double factor : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= factor * magnitude * (1.0 + 1e-9)) return factor * magnitude;
  }
  return 10.0 * magnitude;
}

std::string HistogramFigureSvg(const std::string& title,
                               const std::vector<HistogramPanel>& panels) {
  constexpr double kPlotHeight = 200.0;
  constexpr double kPanelTop = 30.0;     // panel title
  constexpr double kPanelBottom = 48.0;  // x ticks and label
  std::vector<std::vector<std::string>> legends;
  std::vector<std::string> all_labels;
  double height = kTitleHeight + 10.0;
  for (const HistogramPanel& panel : panels) {
    std::vector<std::string> labels;
    for (const HistogramSeries& series : panel.series) {
      labels.push_back(series.label + " (n=" + std::to_string(series.values.size()) + ")");
    }
    all_labels.insert(all_labels.end(), labels.begin(), labels.end());
    height += kPanelTop + kPlotHeight + kPanelBottom + kLegendRow * labels.size() + 8.0;
    legends.push_back(std::move(labels));
  }
  const double figure_width = WidthFor(kMarginLeft, all_labels);
  Svg svg(figure_width, height);
  svg.Text(figure_width / 2, 24, title, "middle", 15.0);

  double panel_y = kTitleHeight;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const HistogramPanel& panel = panels[p];
    const double y_top = panel_y + kPanelTop;
    const double y_bottom = y_top + kPlotHeight;
    const double left = kMarginLeft;
    const double right = figure_width - kMarginRight;
    svg.Text((left + right) / 2, panel_y + 18, panel.title, "middle", 13.0);
    const double legend_y = y_bottom + kPanelBottom + 4;
    panel_y = legend_y + kLegendRow * legends[p].size() + 8.0 - 4.0;

    double low = 0.0, high = 0.0;
    bool any = false;
    bool same_size = true;
    for (const HistogramSeries& series : panel.series) {
      same_size = same_size && series.values.size() == panel.series.front().values.size();
      for (const double v : series.values) {
        if (!std::isfinite(v)) continue;
        low = any ? std::min(low, v) : v;
        high = any ? std::max(high, v) : v;
        any = true;
      }
    }
    if (!any) {
      svg.Text((left + right) / 2, (y_top + y_bottom) / 2, "no data");
      continue;
    }
    const double width = NiceStep(std::max(high - low, 1e-9), 12);
    const double origin = std::floor(low / width) * width;
    const int bins = std::max(1, static_cast<int>(std::ceil((high - origin) / width - 1e-9)));
    // Counts, or per-series shares in % when the groups differ in size.
    std::vector<std::vector<double>> heights;
    double max_height = 0.0;
    for (const HistogramSeries& series : panel.series) {
      const Histogram histogram = MakeHistogram(series.values, origin, width, bins);
      std::vector<double> h;
      for (const int c : histogram.counts) {
        h.push_back(same_size ? c : 100.0 * c / std::max<double>(1.0, series.values.size()));
      }
      for (const double v : h) max_height = std::max(max_height, v);
      heights.push_back(std::move(h));
    }
    max_height = std::max(max_height, same_size ? 1.0 : 1e-9);
    const double value_step =
        same_size ? std::max(1.0, NiceStep(max_height, 5)) : NiceStep(max_height, 5);
    const double value_top = std::ceil(max_height / value_step - 1e-9) * value_step;
    DrawValueAxis(svg, left, right, y_bottom, y_top, value_top, value_step,
                  same_size ? "packages" : "share of packages (%)");

    const double bin_pixels = (right - left) / bins;
    const double bar_pixels = bin_pixels * 0.9 / static_cast<double>(heights.size());
    for (std::size_t sidx = 0; sidx < heights.size(); ++sidx) {
      for (int b = 0; b < bins; ++b) {
        const double value = heights[sidx][static_cast<std::size_t>(b)];
        if (value == 0.0) continue;
        const double h = (y_bottom - y_top) * value / value_top;
        const double x = left + bin_pixels * b + bin_pixels * 0.05 + bar_pixels * sidx;
        svg.Rect(x, y_bottom - h, bar_pixels, h, Colour(sidx), "bar");
      }
    }
    const int label_every = std::max(1, bins / 12);
    for (int b = 0; b <= bins; b += label_every) {
      const double x = left + bin_pixels * b;
      svg.Line(x, y_bottom, x, y_bottom + 4);
      svg.Text(x, y_bottom + 17, TickLabel(origin + width * b, width));
    }
    svg.Line(left, y_bottom, right, y_bottom);
    svg.Text((left + right) / 2, y_bottom + 36, panel.x_label);
    DrawLegend(svg, left, legend_y + 10, legends[p]);
  }
  return svg.Finish();
}

std::string ErrorBarFigureSvg(const std::string& title, const std::vector<ErrorBarPanel>& panels) {
  constexpr double kPlotHeight = 260.0;
  constexpr double kGap = 80.0;  // between panels: the next panel's axis labels
  std::vector<std::string> labels;
  if (!panels.empty()) {
    for (const ErrorBarSeries& s : panels.front().series) labels.push_back(s.label);
  }
  const double y_top = kTitleHeight + 30.0;
  const double y_bottom = y_top + kPlotHeight;
  const double legend_y = y_bottom + 40.0;
  const double height = legend_y + kLegendRow * labels.size() + 30.0;
  const double figure_width = WidthFor(kMarginLeft, labels);
  Svg svg(figure_width, height);
  svg.Text(figure_width / 2, 24, title, "middle", 15.0);
  std::size_t total_categories = 0;
  for (const ErrorBarPanel& panel : panels) total_categories += panel.categories.size();
  if (total_categories == 0 || labels.empty()) {
    svg.Text(figure_width / 2, (y_top + y_bottom) / 2, "no data");
    return svg.Finish();
  }
  // Panel widths in proportion to their categories.
  const double usable =
      figure_width - kMarginLeft - kMarginRight - kGap * static_cast<double>(panels.size() - 1);
  double left = kMarginLeft;
  for (const ErrorBarPanel& panel : panels) {
    const double right = left + usable * panel.categories.size() / total_categories;
    svg.Text((left + right) / 2, y_top - 12, panel.title, "middle", 13.0);
    double high = 0.0;
    for (const ErrorBarSeries& s : panel.series) {
      for (const double v : s.values) high = std::max(high, v);
      for (const double v : s.highs) high = std::max(high, v);
    }
    if (!(high > 0.0)) high = 1.0;
    const double step = NiceStep(high, 5);
    const double top = std::ceil(high / step - 1e-9) * step;
    DrawValueAxis(svg, left, right, y_bottom, y_top, top, step, panel.y_label);
    const auto y_of = [&](double v) { return y_bottom - (y_bottom - y_top) * v / top; };
    const double group_pixels = (right - left) / static_cast<double>(panel.categories.size());
    const double bar_pixels =
        group_pixels * 0.7 / static_cast<double>(std::max<std::size_t>(1, panel.series.size()));
    for (std::size_t c = 0; c < panel.categories.size(); ++c) {
      const double group_x = left + group_pixels * c;
      for (std::size_t s = 0; s < panel.series.size(); ++s) {
        const ErrorBarSeries& series = panel.series[s];
        if (c >= series.values.size()) continue;
        const double x = group_x + group_pixels * 0.15 + bar_pixels * s;
        const double value = series.values[c];
        svg.Rect(x, y_of(value), bar_pixels, y_bottom - y_of(value), Colour(s), "bar");
        if (c < series.lows.size() && c < series.highs.size()) {
          const double mid = x + bar_pixels / 2;
          const double whisker = std::min(6.0, bar_pixels / 3);
          const double y_low = y_of(series.lows[c]);
          const double y_high = y_of(series.highs[c]);
          svg.Line(mid, y_low, mid, y_high, "#000000", 1.5);
          svg.Line(mid - whisker, y_low, mid + whisker, y_low, "#000000", 1.5);
          svg.Line(mid - whisker, y_high, mid + whisker, y_high, "#000000", 1.5);
        }
      }
      svg.Text(group_x + group_pixels / 2, y_bottom + 18, panel.categories[c]);
    }
    svg.Line(left, y_bottom, right, y_bottom);
    left = right + kGap;
  }
  DrawLegend(svg, kMarginLeft, legend_y, labels);
  svg.Text(figure_width / 2, height - 12, "black lines: bootstrap 95% confidence interval",
           "middle", 11.0);
  return svg.Finish();
}

namespace {

constexpr const char* kBandPalette[] = {
    "#dbe9f6", "#fde3cf", "#dff0d8", "#efdcea", "#e6e0f3", "#fff2cc", "#d9f2f2", "#f2dede",
    "#e8e8e8", "#f6e8c3", "#c9e4de", "#f9d5e5", "#e2f0cb", "#d6d2f0", "#fbe7c6", "#cde7f0"};

// "M x y L x y ..." of one line, broken at NaN values (a new "M" after each gap).
std::string PathOf(const TimeSeriesLine& line, const std::function<double(double)>& x_of,
                   const std::function<double(double)>& y_of) {
  std::string d;
  bool pen_down = false;
  // At most ~2000 points per line: every k-th sample (the figure is 640 px wide).
  const std::size_t n = std::min(line.t.size(), line.v.size());
  const std::size_t stride = std::max<std::size_t>(1, n / 2000);
  for (std::size_t i = 0; i < n; i += stride) {
    if (!std::isfinite(line.v[i]) || !std::isfinite(line.t[i])) {
      pen_down = false;
      continue;
    }
    d += (pen_down ? " L" : (d.empty() ? "M" : " M")) + Num(x_of(line.t[i])) + " " +
         Num(y_of(line.v[i]));
    pen_down = true;
  }
  return d;
}

}  // namespace

std::string TimeSeriesFigureSvg(const std::string& title, const std::string& x_label,
                                const std::vector<TimeSeriesPanel>& panels,
                                const std::vector<TimeBand>& bands) {
  constexpr double kPlotHeight = 150.0;
  constexpr double kPanelTop = 26.0;
  constexpr double kPanelGap = 14.0;
  // Band labels in order of first appearance: one colour each.
  std::vector<std::string> band_labels;
  for (const TimeBand& band : bands) {
    if (std::find(band_labels.begin(), band_labels.end(), band.label) == band_labels.end()) {
      band_labels.push_back(band.label);
    }
  }
  // Lines take their colour from their place in their panel. The legend lists each (colour,
  // dash, label) once: "estimate" and "reference" once for four panels of them; the panel's
  // title is added only where one colour means different things in different panels.
  struct LegendEntry {
    std::size_t colour;
    bool dashed;
    std::string label;
  };
  std::vector<LegendEntry> entries;
  bool ambiguous = false;
  for (const TimeSeriesPanel& panel : panels) {
    for (std::size_t i = 0; i < panel.lines.size(); ++i) {
      for (const LegendEntry& e : entries) {
        if (e.colour == i && e.dashed == panel.lines[i].dashed && e.label != panel.lines[i].label) {
          ambiguous = true;
        }
      }
      entries.push_back({i, panel.lines[i].dashed, panel.lines[i].label});
    }
  }
  if (ambiguous) {
    entries.clear();
    for (const TimeSeriesPanel& panel : panels) {
      for (std::size_t i = 0; i < panel.lines.size(); ++i) {
        entries.push_back({i, panel.lines[i].dashed, panel.title + ": " + panel.lines[i].label});
      }
    }
  } else {
    std::vector<LegendEntry> unique;
    for (const LegendEntry& e : entries) {
      if (std::none_of(unique.begin(), unique.end(), [&](const LegendEntry& u) {
            return u.colour == e.colour && u.dashed == e.dashed && u.label == e.label;
          })) {
        unique.push_back(e);
      }
    }
    entries = std::move(unique);
  }
  std::vector<std::string> line_labels;
  for (const LegendEntry& e : entries) line_labels.push_back(e.label);
  const double figure_width = WidthFor(kMarginLeft + 14, line_labels);
  const double left = kMarginLeft + 10.0;
  const double right = figure_width - kMarginRight;
  double longest_band = 0.0;
  for (const std::string& label : band_labels)
    longest_band = std::max(longest_band, TextWidth(label));
  const int band_columns = std::max(
      1, static_cast<int>((figure_width - kMarginLeft - kMarginRight) / (longest_band + 30.0)));
  const double band_rows = std::ceil(static_cast<double>(band_labels.size()) / band_columns);
  const double plots_bottom =
      kTitleHeight + (kPanelTop + kPlotHeight + kPanelGap) * static_cast<double>(panels.size());
  const double x_axis_y = plots_bottom + 30.0;
  const double lines_legend_y = x_axis_y + 24.0;
  const double bands_legend_y = lines_legend_y + kLegendRow * line_labels.size() + 12.0;
  const double height = bands_legend_y + kLegendRow * (band_rows + 1) + 10.0;
  Svg svg(figure_width, height);
  svg.Text(figure_width / 2, 24, title, "middle", 15.0);

  double t_low = 0.0, t_high = 0.0;
  bool any_time = false;
  for (const TimeSeriesPanel& panel : panels) {
    for (const TimeSeriesLine& line : panel.lines) {
      for (const double t : line.t) {
        if (!std::isfinite(t)) continue;
        t_low = any_time ? std::min(t_low, t) : t;
        t_high = any_time ? std::max(t_high, t) : t;
        any_time = true;
      }
    }
  }
  if (!any_time || !(t_high > t_low)) {
    svg.Text(figure_width / 2, height / 2, "no samples");
    return svg.Finish();
  }
  t_low = 0.0;
  const auto x_of = [&](double t) {
    return left + (right - left) * (t - t_low) / (t_high - t_low);
  };

  for (std::size_t p = 0; p < panels.size(); ++p) {
    const TimeSeriesPanel& panel = panels[p];
    const double y_top = kTitleHeight + (kPanelTop + kPlotHeight + kPanelGap) * p + kPanelTop;
    const double y_bottom = y_top + kPlotHeight;
    for (const TimeBand& band : bands) {
      const double x0 = x_of(std::clamp(band.start, t_low, t_high));
      const double x1 = x_of(std::clamp(band.end, t_low, t_high));
      if (x1 <= x0) continue;
      const std::size_t colour =
          std::find(band_labels.begin(), band_labels.end(), band.label) - band_labels.begin();
      svg.Rect(x0, y_top, x1 - x0, y_bottom - y_top, kBandPalette[colour % std::size(kBandPalette)],
               "band");
    }
    double low = 0.0, high = 0.0;
    bool any = false;
    for (const TimeSeriesLine& line : panel.lines) {
      for (const double v : line.v) {
        if (!std::isfinite(v)) continue;
        low = any ? std::min(low, v) : v;
        high = any ? std::max(high, v) : v;
        any = true;
      }
    }
    if (!any) low = 0.0, high = 1.0;
    if (high - low < 1e-9) low -= 0.5, high += 0.5;
    const double step = NiceStep(high - low, 4);
    low = std::floor(low / step + 1e-9) * step;
    high = std::ceil(high / step - 1e-9) * step;
    svg.Text((left + right) / 2, y_top - 8, panel.title, "middle", 13.0);
    DrawRangeAxis(svg, left, right, y_bottom, y_top, low, high, step, panel.y_label);
    const auto y_of = [&](double v) {
      return y_bottom - (y_bottom - y_top) * (v - low) / (high - low);
    };
    for (std::size_t i = 0; i < panel.lines.size(); ++i) {
      svg.Path(PathOf(panel.lines[i], x_of, y_of), Colour(i), panel.lines[i].dashed);
    }
    svg.Line(left, y_bottom, right, y_bottom, "#808080");
  }
  const double t_step = NiceStep(t_high - t_low, 10);
  for (double t = 0.0; t <= t_high + 1e-9; t += t_step) {
    svg.Line(x_of(t), plots_bottom, x_of(t), plots_bottom + 4);
    svg.Text(x_of(t), plots_bottom + 17, TickLabel(t, t_step));
  }
  svg.Text((left + right) / 2, x_axis_y, x_label);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const double y = lines_legend_y + kLegendRow * static_cast<double>(i);
    const std::string sample =
        "M" + Num(kMarginLeft) + " " + Num(y - 4) + " L" + Num(kMarginLeft + 22) + " " + Num(y - 4);
    svg.Path(sample, Colour(entries[i].colour), entries[i].dashed);
    svg.Text(kMarginLeft + 28, y, entries[i].label, "start");
  }
  svg.Text(kMarginLeft, bands_legend_y, "shaded: the mission's state", "start", 11.0);
  const double column_width = (figure_width - kMarginLeft - kMarginRight) / band_columns;
  for (std::size_t i = 0; i < band_labels.size(); ++i) {
    const double x = kMarginLeft + column_width * static_cast<double>(i % band_columns);
    const double y = bands_legend_y + kLegendRow * (1.0 + static_cast<double>(i / band_columns));
    svg.Rect(x, y - 9, 10, 10, kBandPalette[i % std::size(kBandPalette)], "legend");
    svg.Text(x + 14, y, band_labels[i], "start");
  }
  return svg.Finish();
}

}  // namespace sortie::app
