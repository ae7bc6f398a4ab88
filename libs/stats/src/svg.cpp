#include "tava/stats/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "tava/stats/table.hpp"

namespace tava::stats {

namespace {

const char* const kPalette[] = {"#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442", "#000000"};
constexpr const char* kFont = "font-family=\"Helvetica, Arial, 'DejaVu Sans', sans-serif\"";

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// Tick label with as many decimals as the tick step needs.
std::string tick_label(double v, double step) {
  int decimals = 0;
  while (decimals < 6 &&
         std::fabs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-6) {
    ++decimals;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::fabs(v) < step * 1e-9 ? 0.0 : v);
  return buf;
}

std::string text(double x, double y, const std::string& s, const std::string& attrs) {
  return "<text x=\"" + num(x) + "\" y=\"" + num(y) + "\" " + attrs + ">" + html_escape(s) + "</text>\n";
}

std::string line(double x1, double y1, double x2, double y2, const std::string& attrs) {
  return "<line x1=\"" + num(x1) + "\" y1=\"" + num(y1) + "\" x2=\"" + num(x2) + "\" y2=\"" + num(y2) + "\" " + attrs +
         "/>\n";
}

// Splits a label into lines of at most `max_chars` characters, breaking after '-' or at ' '.
std::vector<std::string> wrap(const std::string& label, std::size_t max_chars) {
  std::vector<std::string> lines;
  std::string rest = label;
  while (rest.size() > max_chars) {
    std::size_t cut = std::string::npos;
    for (std::size_t i = std::min(max_chars, rest.size() - 1); i > 0; --i) {
      if (rest[i] == ' ' || rest[i - 1] == '-') {
        cut = i;
        break;
      }
    }
    if (cut == std::string::npos) break;
    lines.push_back(rest.substr(0, rest[cut] == ' ' ? cut : cut));
    rest = rest.substr(rest[cut] == ' ' ? cut + 1 : cut);
  }
  lines.push_back(rest);
  return lines;
}

struct Frame {
  double left, right, top, bottom;  // plot area in pixels
  double lo, hi;                    // y data range
  [[nodiscard]] double y(double v) const { return bottom - (v - lo) / (hi - lo) * (bottom - top); }
};

std::string open_svg(int width, int height, const std::string& title) {
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(width) + "\" height=\"" +
                  std::to_string(height) + "\" viewBox=\"0 0 " + std::to_string(width) + " " + std::to_string(height) +
                  "\" role=\"img\" aria-label=\"" + html_escape(title) + "\">\n";
  s += "<title>" + html_escape(title) + "</title>\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  s += text(width / 2.0, 24, title,
            std::string(kFont) + " font-size=\"15\" font-weight=\"bold\" text-anchor=\"middle\" fill=\"#222\"");
  return s;
}

// Horizontal grid lines, y tick labels and the rotated y-axis label.
std::string y_axis(const Frame& f, const std::vector<double>& ticks, const std::string& label) {
  std::string s;
  const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1.0;
  for (double t : ticks) {
    s += line(f.left, f.y(t), f.right, f.y(t), "stroke=\"#e3e3e3\" stroke-width=\"1\"");
    s += text(f.left - 6, f.y(t) + 4, tick_label(t, step),
              std::string(kFont) + " font-size=\"11\" text-anchor=\"end\" fill=\"#444\"");
  }
  s += line(f.left, f.top, f.left, f.bottom, "stroke=\"#888\" stroke-width=\"1\"");
  const double cy = (f.top + f.bottom) / 2.0;
  s += "<text transform=\"translate(16 " + num(cy) + ") rotate(-90)\" " + kFont +
       " font-size=\"12\" text-anchor=\"middle\" fill=\"#333\">" + html_escape(label) + "</text>\n";
  return s;
}

}  // namespace

std::string palette_colour(std::size_t i) {
  return kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) {
    const double pad = std::fabs(lo) > 0 ? std::fabs(lo) * 0.1 : 1.0;
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (m * mag >= raw * 0.999) {
      step = m * mag;
      break;
    }
  }
  const double first = std::floor(lo / step + 1e-9) * step;
  const double last = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> ticks;
  for (double t = first; t <= last + step * 1e-6; t += step) ticks.push_back(std::fabs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

std::string render_svg(const BarChart& c) {
  const std::size_t m = c.values.size();
  const auto err = [&](std::size_t i) { return i < c.errors.size() && std::isfinite(c.errors[i]) ? c.errors[i] : 0.0; };
  double data_lo = 0.0, data_hi = 0.0;
  for (std::size_t i = 0; i < m; ++i) {
    data_lo = std::min(data_lo, c.values[i] - err(i));
    data_hi = std::max(data_hi, c.values[i] + err(i));
  }
  if (data_hi <= data_lo) data_hi = data_lo + 1.0;
  const double span = data_hi - data_lo;
  const double bracket_step = span * 0.09;
  const double hi_with_brackets =
      data_hi + (c.brackets.empty() ? 0.0 : bracket_step * (static_cast<double>(c.brackets.size()) + 0.6));
  const auto ticks = nice_ticks(c.y_min.value_or(data_lo), c.y_max.value_or(hi_with_brackets), 5);

  Frame f{64.0, c.width - 16.0, 44.0, c.height - (c.note.empty() ? 58.0 : 74.0), ticks.front(), ticks.back()};
  std::string s = open_svg(c.width, c.height, c.title);
  s += y_axis(f, ticks, c.y_label);
  const double band = (f.right - f.left) / static_cast<double>(std::max<std::size_t>(m, 1));
  const double bar = band * 0.62;
  const auto centre = [&](std::size_t i) { return f.left + band * (static_cast<double>(i) + 0.5); };
  const double zero = f.y(std::clamp(0.0, f.lo, f.hi));
  const auto max_chars = static_cast<std::size_t>(std::max(6.0, band / 6.8));
  for (std::size_t i = 0; i < m; ++i) {
    const double x = centre(i), top = f.y(c.values[i]);
    s += "<rect x=\"" + num(x - bar / 2) + "\" y=\"" + num(std::min(top, zero)) + "\" width=\"" + num(bar) +
         "\" height=\"" + num(std::fabs(zero - top)) + "\" fill=\"" + palette_colour(i) +
         "\" fill-opacity=\"0.85\"/>\n";
    if (err(i) > 0.0) {
      const double y1 = f.y(c.values[i] - err(i)), y2 = f.y(c.values[i] + err(i));
      const std::string stroke = "stroke=\"#222\" stroke-width=\"1.5\"";
      s += line(x, y1, x, y2, stroke) + line(x - 7, y1, x + 7, y1, stroke) + line(x - 7, y2, x + 7, y2, stroke);
    }
    // Mean printed inside the bar near its base, where it cannot collide with error bars or brackets.
    char value_text[32];
    std::snprintf(value_text, sizeof value_text, "%.2f", c.values[i]);
    if (std::fabs(zero - top) > 22) {
      s += text(x, c.values[i] >= 0 ? zero - 8 : zero + 16, value_text,
                std::string(kFont) + " font-size=\"11\" text-anchor=\"middle\" fill=\"#ffffff\" font-weight=\"bold\"");
    }
    const auto lines = wrap(i < c.categories.size() ? c.categories[i] : "", max_chars);
    for (std::size_t l = 0; l < lines.size(); ++l) {
      s += text(x, f.bottom + 17 + 14.0 * static_cast<double>(l), lines[l],
                std::string(kFont) + " font-size=\"12\" text-anchor=\"middle\" fill=\"#222\"");
    }
  }
  s += line(f.left, zero, f.right, zero, "stroke=\"#888\" stroke-width=\"1\"");
  // Brackets, shortest first so that wider ones sit above.
  auto brackets = c.brackets;
  std::stable_sort(brackets.begin(), brackets.end(), [](const auto& x, const auto& y) {
    return (x.b > x.a ? x.b - x.a : x.a - x.b) < (y.b > y.a ? y.b - y.a : y.a - y.b);
  });
  for (std::size_t k = 0; k < brackets.size(); ++k) {
    const auto& b = brackets[k];
    if (b.a >= m || b.b >= m) continue;
    const double level = f.y(data_hi + bracket_step * (static_cast<double>(k) + 0.5));
    const double x1 = centre(std::min(b.a, b.b)) + 4, x2 = centre(std::max(b.a, b.b)) - 4;
    s += "<path d=\"M" + num(x1) + " " + num(level + 6) + " V" + num(level) + " H" + num(x2) + " V" + num(level + 6) +
         "\" fill=\"none\" stroke=\"#444\" stroke-width=\"1.2\"/>\n";
    s += text((x1 + x2) / 2, level - 3, b.label,
              std::string(kFont) + " font-size=\"12\" text-anchor=\"middle\" fill=\"#222\"");
  }
  if (!c.note.empty()) {
    s += text(c.width / 2.0, c.height - 10.0, c.note,
              std::string(kFont) + " font-size=\"11\" text-anchor=\"middle\" fill=\"#666\"");
  }
  return s + "</svg>\n";
}

std::string render_svg(const LineChart& c) {
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const auto& sr : c.series) {
    for (std::size_t i = 0; i < sr.y.size() && i < sr.x.size(); ++i) {
      const double b = i < sr.band.size() && std::isfinite(sr.band[i]) ? sr.band[i] : 0.0;
      x_lo = std::min(x_lo, sr.x[i]);
      x_hi = std::max(x_hi, sr.x[i]);
      y_lo = std::min(y_lo, sr.y[i] - b);
      y_hi = std::max(y_hi, sr.y[i] + b);
    }
  }
  if (!std::isfinite(x_lo)) x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
  if (x_hi <= x_lo) x_hi = x_lo + 1;
  const auto ticks = nice_ticks(c.y_min.value_or(y_lo), c.y_max.value_or(y_hi), 5);
  const auto x_ticks = nice_ticks(x_lo, x_hi, 8);

  const double legend_rows = std::ceil(static_cast<double>(c.series.size()) / 3.0);
  Frame f{64.0,          c.width - 20.0, 44.0 + 18.0 * legend_rows, c.height - (c.note.empty() ? 48.0 : 64.0),
          ticks.front(), ticks.back()};
  const auto px = [&](double x) { return f.left + (x - x_lo) / (x_hi - x_lo) * (f.right - f.left); };
  std::string s = open_svg(c.width, c.height, c.title);
  s += y_axis(f, ticks, c.y_label);
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1.0;
  for (double t : x_ticks) {
    if (t < x_lo - 1e-9 || t > x_hi + 1e-9) continue;
    s += line(px(t), f.bottom, px(t), f.bottom + 4, "stroke=\"#888\"");
    s += text(px(t), f.bottom + 17, tick_label(t, x_step),
              std::string(kFont) + " font-size=\"11\" text-anchor=\"middle\" fill=\"#444\"");
  }
  s += line(f.left, f.bottom, f.right, f.bottom, "stroke=\"#888\" stroke-width=\"1\"");
  s += text((f.left + f.right) / 2, f.bottom + 34, c.x_label,
            std::string(kFont) + " font-size=\"12\" text-anchor=\"middle\" fill=\"#333\"");

  for (std::size_t k = 0; k < c.series.size(); ++k) {
    const auto& sr = c.series[k];
    const std::size_t n = std::min(sr.x.size(), sr.y.size());
    if (n == 0) continue;
    const std::string colour = palette_colour(k);
    if (!sr.band.empty()) {
      std::string points;
      for (std::size_t i = 0; i < n; ++i) points += num(px(sr.x[i])) + "," + num(f.y(sr.y[i] + sr.band[i])) + " ";
      for (std::size_t i = n; i-- > 0;) points += num(px(sr.x[i])) + "," + num(f.y(sr.y[i] - sr.band[i])) + " ";
      s += "<polygon points=\"" + points + "\" fill=\"" + colour + "\" fill-opacity=\"0.18\" stroke=\"none\"/>\n";
    }
    std::string points;
    for (std::size_t i = 0; i < n; ++i) points += num(px(sr.x[i])) + "," + num(f.y(sr.y[i])) + " ";
    s += "<polyline points=\"" + points + "\" fill=\"none\" stroke=\"" + colour +
         "\" stroke-width=\"2.2\" stroke-linejoin=\"round\"/>\n";
    // Legend: up to three entries per row under the title.
    const double lx = 70.0 + static_cast<double>(k % 3) * ((c.width - 90.0) / 3.0);
    const double ly = 46.0 + 18.0 * std::floor(static_cast<double>(k) / 3.0);
    s += "<rect x=\"" + num(lx) + "\" y=\"" + num(ly - 9) + "\" width=\"18\" height=\"10\" fill=\"" + colour +
         "\" fill-opacity=\"0.35\" stroke=\"" + colour + "\" stroke-width=\"2\"/>\n";
    s += text(lx + 24, ly, sr.name, std::string(kFont) + " font-size=\"12\" fill=\"#222\"");
  }
  if (!c.note.empty()) {
    s += text(c.width / 2.0, c.height - 10.0, c.note,
              std::string(kFont) + " font-size=\"11\" text-anchor=\"middle\" fill=\"#666\"");
  }
  return s + "</svg>\n";
}

}  // namespace tava::stats
