#include "tava/stats/table.hpp"

#include <utility>

#include "tava/stats/csv.hpp"

namespace tava::stats {

namespace {

char alignment(const TextTable& t, std::size_t c) {
  if (c < t.align.size()) return t.align[c];
  return c == 0 ? 'l' : 'r';
}

std::string replace_all(std::string s, std::string_view from, std::string_view to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

}  // namespace

std::string markdown_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|' || c == '\\' || c == '`') out += '\\';
    if (c == '\n') {
      out += "<br>";
      continue;
    }
    out += c;
  }
  return out;
}

std::string latex_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '\\':
        out += "\\textbackslash{}";
        break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~':
        out += "\\textasciitilde{}";
        break;
      case '^':
        out += "\\textasciicircum{}";
        break;
      case '<':
        out += "$<$";
        break;
      case '>':
        out += "$>$";
        break;
      case '*':
        out += "$^{*}$";
        break;
      default:
        out += c;
    }
  }
  // Consecutive stars become one superscript: $^{*}$$^{*}$ → $^{**}$.
  out = replace_all(out, "$^{*}$$^{*}$$^{*}$", "$^{***}$");
  out = replace_all(out, "$^{*}$$^{*}$", "$^{**}$");
  const std::pair<std::string_view, std::string_view> symbols[] = {
      {"±", "$\\pm$"},     {"−", "$-$"},       {"∞", "$\\infty$"},
      {"η²", "$\\eta^2$"}, {"η", "$\\eta$"},   {"ε", "$\\varepsilon$"},
      {"²", "$^2$"},       {"×", "$\\times$"}, {"†", "$^{\\dagger}$"},
      {"—", "---"},        {"–", "--"}};
  for (const auto& [from, to] : symbols) out = replace_all(out, from, to);
  return out;
}

std::string html_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string to_markdown(const TextTable& t) {
  std::string out;
  if (!t.caption.empty()) out += "**" + markdown_escape(t.caption) + "**\n\n";
  out += "|";
  for (const auto& h : t.header) {
    out += ' ';
    out += markdown_escape(h);
    out += " |";
  }
  out += "\n|";
  for (std::size_t c = 0; c < t.header.size(); ++c) {
    const char a = alignment(t, c);
    out += a == 'r' ? " ---: |" : a == 'c' ? " :---: |" : " :--- |";
  }
  out += "\n";
  for (const auto& row : t.rows) {
    out += "|";
    for (const auto& cell : row) {
      out += ' ';
      out += markdown_escape(cell);
      out += " |";
    }
    out += "\n";
  }
  if (!t.notes.empty()) {
    out += "\n";
    // One paragraph, a hard line break ("  ") after each note; a leading '*' must not start a list.
    for (std::size_t i = 0; i < t.notes.size(); ++i) {
      const std::string& n = t.notes[i];
      if (n.rfind('*', 0) == 0) out += '\\';
      out += markdown_escape(n);
      out += i + 1 < t.notes.size() ? "  \n" : "\n";
    }
  }
  return out;
}

std::string to_latex(const TextTable& t) {
  std::string spec;
  for (std::size_t c = 0; c < t.header.size(); ++c) spec += alignment(t, c);
  std::string out = "\\begin{table}[ht]\n\\centering\n";
  if (!t.caption.empty()) out += "\\caption{" + latex_escape(t.caption) + "}\n";
  out += "\\begin{tabular}{" + spec + "}\n\\toprule\n";
  const auto line = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < cells.size(); ++c) s += (c ? " & " : "") + latex_escape(cells[c]);
    return s + " \\\\\n";
  };
  out += line(t.header) + "\\midrule\n";
  for (const auto& row : t.rows) out += line(row);
  out += "\\bottomrule\n\\end{tabular}\n";
  if (!t.notes.empty()) {
    out += "\\par\\smallskip\n{\\footnotesize\n";
    for (const auto& n : t.notes) out += latex_escape(n) + "\\par\n";
    out += "}\n";
  }
  return out + "\\end{table}\n";
}

std::string to_csv(const TextTable& t) {
  const auto line = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c) s += ',';
      s += csv_field(cells[c]);
    }
    return s + "\r\n";
  };
  std::string out = line(t.header);
  for (const auto& row : t.rows) out += line(row);
  return out;
}

std::string to_html(const TextTable& t) {
  std::string out = "<table>\n";
  if (!t.caption.empty()) out += "<caption>" + html_escape(t.caption) + "</caption>\n";
  const auto style = [&](std::size_t c) {
    const char a = alignment(t, c);
    return std::string(a == 'r' ? " class=\"r\"" : a == 'c' ? " class=\"c\"" : "");
  };
  out += "<thead><tr>";
  for (std::size_t c = 0; c < t.header.size(); ++c) out += "<th" + style(c) + ">" + html_escape(t.header[c]) + "</th>";
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    out += "<tr>";
    for (std::size_t c = 0; c < row.size(); ++c) out += "<td" + style(c) + ">" + html_escape(row[c]) + "</td>";
    out += "</tr>\n";
  }
  out += "</tbody>\n</table>\n";
  for (const auto& n : t.notes) out += "<p class=\"note\">" + html_escape(n) + "</p>\n";
  return out;
}

}  // namespace tava::stats
