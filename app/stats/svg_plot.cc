#include "app/stats/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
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

void DrawLegend(Svg& svg, double x, double y, const std::vector<std::string>& labels) {
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const double row = y + 16.0 * static_cast<double>(i);
    svg.Rect(x, row - 9, 10, 10, Colour(i), "legend");
    svg.Text(x + 14, row, labels[i], "start");
  }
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
  constexpr double kPanelHeight = 250.0;
  constexpr double kPanelTop = 30.0;     // panel title
  constexpr double kPanelBottom = 48.0;  // x ticks and label
  const double height = kTitleHeight + kPanelHeight * static_cast<double>(panels.size()) + 10.0;
  Svg svg(kWidth, height);
  svg.Text(kWidth / 2, 24, title, "middle", 15.0);

  for (std::size_t p = 0; p < panels.size(); ++p) {
    const HistogramPanel& panel = panels[p];
    const double panel_y = kTitleHeight + kPanelHeight * static_cast<double>(p);
    const double y_top = panel_y + kPanelTop;
    const double y_bottom = panel_y + kPanelHeight - kPanelBottom;
    const double left = kMarginLeft;
    const double right = kWidth - kMarginRight - 150.0;  // legend on the right
    svg.Text((left + right) / 2, panel_y + 18, panel.title, "middle", 13.0);

    double low = 0.0, high = 0.0;
    bool any = false;
    for (const HistogramSeries& series : panel.series) {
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
    std::vector<Histogram> histograms;
    int max_count = 1;
    for (const HistogramSeries& series : panel.series) {
      histograms.push_back(MakeHistogram(series.values, origin, width, bins));
      for (const int c : histograms.back().counts) max_count = std::max(max_count, c);
    }
    const double count_step = std::max(1.0, NiceStep(max_count, 5));
    const double count_top = std::ceil(max_count / count_step) * count_step;
    DrawValueAxis(svg, left, right, y_bottom, y_top, count_top, count_step, "packages");

    const double bin_pixels = (right - left) / bins;
    const double bar_pixels = bin_pixels * 0.9 / static_cast<double>(histograms.size());
    for (std::size_t s = 0; s < histograms.size(); ++s) {
      for (int b = 0; b < bins; ++b) {
        const int count = histograms[s].counts[static_cast<std::size_t>(b)];
        if (count == 0) continue;
        const double h = (y_bottom - y_top) * count / count_top;
        const double x = left + bin_pixels * b + bin_pixels * 0.05 + bar_pixels * s;
        svg.Rect(x, y_bottom - h, bar_pixels, h, Colour(s), "bar");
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
    std::vector<std::string> labels;
    for (const HistogramSeries& series : panel.series) {
      labels.push_back(series.label + " (n=" + std::to_string(series.values.size()) + ")");
    }
    DrawLegend(svg, right + 16, y_top + 10, labels);
  }
  return svg.Finish();
}

std::string ErrorBarFigureSvg(const std::string& title, const std::vector<std::string>& categories,
                              const std::string& y_label,
                              const std::vector<ErrorBarSeries>& series) {
  constexpr double kHeight = 380.0;
  Svg svg(kWidth, kHeight);
  svg.Text(kWidth / 2, 24, title, "middle", 15.0);
  const double left = kMarginLeft;
  const double right = kWidth - kMarginRight - 150.0;
  const double y_top = kTitleHeight + 14.0;
  const double y_bottom = kHeight - 60.0;

  double high = 0.0;
  for (const ErrorBarSeries& s : series) {
    for (const double v : s.values) high = std::max(high, v);
    for (const double v : s.highs) high = std::max(high, v);
  }
  if (!(high > 0.0) || categories.empty() || series.empty()) {
    svg.Text((left + right) / 2, (y_top + y_bottom) / 2, "no data");
    return svg.Finish();
  }
  const double step = NiceStep(high, 5);
  const double top = std::ceil(high / step - 1e-9) * step;
  DrawValueAxis(svg, left, right, y_bottom, y_top, top, step, y_label);
  const auto y_of = [&](double v) { return y_bottom - (y_bottom - y_top) * v / top; };

  const double group_pixels = (right - left) / static_cast<double>(categories.size());
  const double bar_pixels = group_pixels * 0.7 / static_cast<double>(series.size());
  for (std::size_t c = 0; c < categories.size(); ++c) {
    const double group_x = left + group_pixels * c;
    for (std::size_t s = 0; s < series.size(); ++s) {
      if (c >= series[s].values.size()) continue;
      const double x = group_x + group_pixels * 0.15 + bar_pixels * s;
      const double value = series[s].values[c];
      svg.Rect(x, y_of(value), bar_pixels, y_bottom - y_of(value), Colour(s), "bar");
      if (c < series[s].lows.size() && c < series[s].highs.size()) {
        const double mid = x + bar_pixels / 2;
        const double whisker = std::min(6.0, bar_pixels / 3);
        const double y_low = y_of(series[s].lows[c]);
        const double y_high = y_of(series[s].highs[c]);
        svg.Line(mid, y_low, mid, y_high, "#000000", 1.5);
        svg.Line(mid - whisker, y_low, mid + whisker, y_low, "#000000", 1.5);
        svg.Line(mid - whisker, y_high, mid + whisker, y_high, "#000000", 1.5);
      }
    }
    svg.Text(group_x + group_pixels / 2, y_bottom + 18, categories[c]);
  }
  svg.Line(left, y_bottom, right, y_bottom);
  std::vector<std::string> labels;
  for (const ErrorBarSeries& s : series) labels.push_back(s.label);
  DrawLegend(svg, right + 16, y_top + 10, labels);
  svg.Text((left + right) / 2, kHeight - 16, "black lines: bootstrap 95% confidence interval",
           "middle", 11.0);
  return svg.Finish();
}

}  // namespace sortie::app
