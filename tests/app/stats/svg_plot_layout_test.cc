// The campaign and trial figures as a reader sees them (issue 21): every legend row lies inside
// the figure, each value axis carries one unit, and groups of different sizes are compared by
// shares, not counts.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <string>

#include "app/stats/svg_plot.h"

namespace sortie::app {
namespace {

double SvgWidth(const std::string& svg) {
  std::smatch match;
  EXPECT_TRUE(std::regex_search(svg, match, std::regex("width=\"([0-9.]+)\"")));
  return std::stod(match[1]);
}

// Every <text text-anchor="start"> (legend rows) ends inside the figure, with the same generous
// 7.2 px per character the layout assumes for 12 px sans-serif.
void ExpectLegendsInside(const std::string& svg) {
  const double width = SvgWidth(svg);
  const std::regex text("<text x=\"([0-9.]+)\" y=\"[0-9.]+\" text-anchor=\"start\"[^>]*>([^<]*)<");
  int rows = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text); it != std::sregex_iterator();
       ++it) {
    const double x = std::stod((*it)[1]);
    const std::string label = (*it)[2];
    EXPECT_LE(x + 7.2 * label.size(), width) << label;
    ++rows;
  }
  EXPECT_GT(rows, 0);
}

TEST(SvgPlotLayout, LongLegendLabelsWidenTheFigureInsteadOfBeingCut) {
  const std::string long_label(140, 'x');
  const std::string histogram = HistogramFigureSvg(
      "t", {{"panel", "s", {{long_label, {1.0, 2.0, 3.0}}, {"short", {1.5, 2.5, 2.7}}}}});
  ExpectLegendsInside(histogram);
  EXPECT_GT(SvgWidth(histogram), 720.0);
  const std::string bars =
      ErrorBarFigureSvg("t", {{"position",
                               "mean absolute error (m)",
                               {"x", "y"},
                               {{long_label, {0.1, 0.2}, {0.05, 0.1}, {0.15, 0.3}}}}});
  ExpectLegendsInside(bars);
}

TEST(SvgPlotLayout, ErrorBarPanelsEachCarryTheirOwnUnit) {
  const std::string svg = ErrorBarFigureSvg(
      "Figure 6.10", {{"position",
                       "mean absolute error (m)",
                       {"x", "y", "z"},
                       {{"a", {0.01, 0.02, 0.01}, {}, {}}}},
                      {"yaw", "mean absolute error (rad)", {"yaw"}, {{"a", {0.3}, {}, {}}}},
                      {"velocity",
                       "mean absolute error (m/s)",
                       {"vx", "vy", "vz"},
                       {{"a", {0.05, 0.04, 0.02}, {}, {}}}}});
  for (const char* label :
       {"mean absolute error (m)<", "mean absolute error (rad)<", "mean absolute error (m/s)<"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  // The yaw bar (0.3 rad) does not squash the position bars: each panel scales to its own data,
  // so the tallest bar of every panel reaches at least half its plot height (260 px).
  const std::regex bar(
      "class=\"bar\" x=\"[0-9.]+\" y=\"[0-9.]+\" width=\"[0-9.]+\" height=\"([0-9.]+)\"");
  std::vector<double> heights;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), bar); it != std::sregex_iterator();
       ++it) {
    heights.push_back(std::stod((*it)[1]));
  }
  ASSERT_EQ(heights.size(), 7u);
  EXPECT_GT(std::max({heights[0], heights[1], heights[2]}), 130.0);
  EXPECT_GT(heights[3], 130.0);
  EXPECT_GT(std::max({heights[4], heights[5], heights[6]}), 130.0);
}

TEST(SvgPlotLayout, GroupsOfDifferentSizesAreComparedByShares) {
  // 10 values in one bin vs 2 in the same bin: as shares both are 100 %, equal bars.
  const std::vector<double> ten(10, 1.5);
  const std::string shares =
      HistogramFigureSvg("t", {{"p", "s", {{"big", ten}, {"small", {1.5, 1.5}}}}});
  EXPECT_NE(shares.find("share of packages (%)"), std::string::npos);
  const std::regex bar(
      "class=\"bar\" x=\"[0-9.]+\" y=\"[0-9.]+\" width=\"[0-9.]+\" height=\"([0-9.]+)\"");
  std::vector<double> heights;
  for (auto it = std::sregex_iterator(shares.begin(), shares.end(), bar);
       it != std::sregex_iterator(); ++it) {
    heights.push_back(std::stod((*it)[1]));
  }
  ASSERT_EQ(heights.size(), 2u);
  EXPECT_EQ(heights[0], heights[1]);
  // Equal sizes: counts.
  const std::string counts =
      HistogramFigureSvg("t", {{"p", "s", {{"a", {1.5, 2.5}}, {"b", {1.5, 1.6}}}}});
  EXPECT_NE(counts.find(">packages<"), std::string::npos);
}

TEST(SvgPlotLayout, TimeSeriesShadeEveryBandAndBreakLinesAtNaN) {
  TimeSeriesLine line{"estimate", {0, 1, 2, 3, 4}, {0, 1, std::nan(""), 3, 4}, false};
  const std::string svg = TimeSeriesFigureSvg(
      "trial", "mission time (s)", {{"x", "x (m)", {line}}, {"yaw", "yaw (rad)", {line}}},
      {{0, 2, "Landed"}, {2, 4, "Hovering"}});
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 0, true);
  std::size_t bands = 0;
  for (std::size_t at = svg.find("class=\"band\""); at != std::string::npos;
       at = svg.find("class=\"band\"", at + 1)) {
    ++bands;
  }
  EXPECT_EQ(bands, 4u);  // two bands in each of two panels
  EXPECT_NE(svg.find(" M"), std::string::npos) << "the NaN starts a new subpath";
  EXPECT_NE(svg.find(">x (m)<"), std::string::npos);
  EXPECT_NE(svg.find(">yaw (rad)<"), std::string::npos);
  EXPECT_NE(svg.find(">Hovering<"), std::string::npos);
  ExpectLegendsInside(svg);
}

}  // namespace
}  // namespace sortie::app
