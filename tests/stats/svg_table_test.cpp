// Tables (Markdown, LaTeX, CSV, HTML) and SVG charts, checked as text.
#include <gtest/gtest.h>

#include "tava/stats/csv.hpp"
#include "tava/stats/svg.hpp"
#include "tava/stats/table.hpp"

namespace {

using namespace tava::stats;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TextTable sample() {
  TextTable t;
  t.caption = "Table 1";
  t.header = {"Measure", "A_1", "B|2"};
  t.rows = {{"trust***", "0.50 ± 0.10", "x & y"}, {"load", "−1", "50% †"}};
  t.notes = {"* p < .05"};
  return t;
}

TEST(Table, Markdown) {
  const auto md = to_markdown(sample());
  EXPECT_NE(md.find("| Measure | A_1 | B\\|2 |\n| :--- | ---: | ---: |\n"), std::string::npos) << md;
  EXPECT_NE(md.find("| trust*** | 0.50 ± 0.10 | x & y |"), std::string::npos) << md;
  EXPECT_NE(md.find("\n\\* p < .05\n"), std::string::npos) << md;  // not a list item
}

TEST(Table, LatexEscapesAndMathSymbols) {
  const auto tex = to_latex(sample());
  EXPECT_NE(tex.find("\\begin{tabular}{lrr}"), std::string::npos) << tex;
  EXPECT_NE(tex.find("Measure & A\\_1 & B|2 \\\\"), std::string::npos) << tex;
  EXPECT_NE(tex.find("trust$^{***}$ & 0.50 $\\pm$ 0.10 & x \\& y \\\\"), std::string::npos) << tex;
  EXPECT_NE(tex.find("load & $-$1 & 50\\% $^{\\dagger}$ \\\\"), std::string::npos) << tex;
  EXPECT_NE(tex.find("$^{*}$ p $<$ .05"), std::string::npos) << tex;
}

TEST(Table, CsvParsesBack) {
  const auto t = parse_csv(to_csv(sample()), "table.csv");
  ASSERT_EQ(t.num_rows(), 2u);
  EXPECT_EQ(t.header()[2], "B|2");
  EXPECT_EQ(t.at(0, 1), "0.50 ± 0.10");
}

TEST(Table, HtmlEscapes) {
  const auto html = to_html(sample());
  EXPECT_NE(html.find("<td class=\"r\">x &amp; y</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<p class=\"note\">* p &lt; .05</p>"), std::string::npos);
}

TEST(Svg, NiceTicks) {
  EXPECT_EQ(nice_ticks(0, 1, 5), (std::vector<double>{0, 0.2, 0.4, 0.6000000000000001, 0.8, 1}));
  const auto t = nice_ticks(3, 97, 5);
  EXPECT_EQ(t.front(), 0);
  EXPECT_EQ(t.back(), 100);
  EXPECT_EQ(nice_ticks(5, 5, 5).size() >= 2, true);
}

TEST(Svg, BarChartHasBarsErrorBarsAndBrackets) {
  BarChart c;
  c.title = "Average trust <by strategy>";
  c.y_label = "trust";
  c.categories = {"non-learner", "non-adaptive-learner", "adaptive-learner"};
  c.values = {0.5, 0.62, 0.71};
  c.errors = {0.03, 0.02, 0.04};
  c.brackets = {{0, 2, "***"}};
  const auto svg = render_svg(c);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("Average trust &lt;by strategy&gt;"), std::string::npos);
  EXPECT_EQ(count(svg, "<rect x="), 3u);         // three bars
  EXPECT_EQ(count(svg, "stroke=\"#222\""), 9u);  // three error bars of three lines each
  EXPECT_EQ(count(svg, "<path d=\"M"), 1u);      // one significance bracket
  EXPECT_NE(svg.find(">***</text>"), std::string::npos);
  EXPECT_NE(svg.find(">non-adaptive-</text>"), std::string::npos);  // long label wrapped at a hyphen
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
}

TEST(Svg, LineChartBandsAndLegend) {
  LineChart c;
  c.title = "Trust over sites";
  c.x_label = "site";
  c.y_label = "trust";
  c.series = {{"A", {1, 2, 3}, {0.5, 0.6, 0.7}, {0.05, 0.05, 0.05}}, {"B", {1, 2, 3}, {0.4, 0.4, 0.5}, {}}};
  const auto svg = render_svg(c);
  EXPECT_EQ(count(svg, "<polygon"), 1u);   // only A has a band
  EXPECT_EQ(count(svg, "<polyline"), 2u);  // two lines
  EXPECT_NE(svg.find(">A</text>"), std::string::npos);
  EXPECT_NE(svg.find(">B</text>"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

}  // namespace
