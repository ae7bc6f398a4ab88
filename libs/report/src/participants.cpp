#include "participants.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "tava/stats/descriptives.hpp"
#include "tava/stats/error.hpp"
#include "tava/stats/format.hpp"

namespace tava::report::detail {

namespace {

// participants.csv's fixed columns before the questionnaire columns (data.md), the last one first found.
constexpr std::string_view kLeading[] = {"viewport_height", "viewport_width", "device", "completed_at",
                                         "started_at",      "excluded",       "pilot",  "recruitment_platform",
                                         "source",          "participant",    "study"};
constexpr std::string_view kAge = "demographics_age", kGender = "demographics_gender";

// The questionnaire columns: after viewport_height (or the last fixed column an older export has) and before
// flag_fast (or the end).
std::pair<std::size_t, std::size_t> questionnaire_columns(const stats::CsvTable& t) {
  std::size_t begin = 0;
  for (const auto name : kLeading) {
    if (const auto c = t.find_column(name)) {
      begin = *c + 1;
      break;
    }
  }
  const std::size_t end = t.find_column("flag_fast").value_or(t.num_columns());
  return {begin, std::max(begin, end)};
}

std::string label_of(const std::string& column) {
  if (column == kAge) return "Age";
  if (column == kGender) return "Gender";
  return column;
}

// 18 → "18", 18.5 → "18.50".
std::string compact(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) return stats::fixed(v, 0);
  return stats::fixed(v, 2);
}

Characteristic characteristic(const stats::CsvTable& t, std::size_t col, const std::vector<std::size_t>& rows) {
  Characteristic c;
  c.column = t.header()[col];
  c.label = label_of(c.column);
  std::vector<std::string> texts;
  std::vector<double> numbers;
  bool numeric = true;
  for (const std::size_t r : rows) {
    if (t.is_missing(r, col)) continue;
    texts.push_back(t.at(r, col));
    const auto v = stats::parse_double(texts.back());
    if (v) numbers.push_back(*v);
    numeric = numeric && v.has_value();
  }
  c.n = texts.size();
  if (numeric) {
    if (numbers.empty()) return c;
    const auto s = stats::summarize(numbers);
    c.mean = s.mean;
    c.sd = s.n > 1 ? s.sd : std::numeric_limits<double>::quiet_NaN();
    c.min = *std::min_element(numbers.begin(), numbers.end());
    c.max = *std::max_element(numbers.begin(), numbers.end());
    return c;
  }
  std::map<std::string, std::size_t> counts;
  for (const auto& x : texts) ++counts[x];
  if (2 * counts.size() > c.n && counts.size() > 10) {
    c.kind = Characteristic::Kind::free_text;
    return c;
  }
  c.kind = Characteristic::Kind::categorical;
  c.counts.assign(counts.begin(), counts.end());
  std::stable_sort(c.counts.begin(), c.counts.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  return c;
}

std::string summary_text(const Characteristic& c) {
  switch (c.kind) {
    case Characteristic::Kind::free_text:
      return std::to_string(c.n) + " answers, free text";
    case Characteristic::Kind::categorical: {
      std::string s;
      for (const auto& [value, count] : c.counts) s += (s.empty() ? "" : ", ") + value + " " + std::to_string(count);
      return s;
    }
    case Characteristic::Kind::numeric:
      break;
  }
  if (c.n == 0) return "no answers";
  const std::string range = "range " + compact(c.min) + "–" + compact(c.max);
  if (!std::isfinite(c.sd)) return stats::fixed(c.mean, 2) + " (" + range + ", n = 1)";
  return stats::fixed(c.mean, 2) + " ± " + stats::fixed(c.sd, 2) + " (" + range + ")";
}

const char* kind_name(Characteristic::Kind k) {
  constexpr const char* names[] = {"numeric", "categorical", "free_text"};  // in Kind's order
  return names[static_cast<int>(k)];
}

}  // namespace

ParticipantsTable participants_table(const stats::CsvTable& participants, const std::string& study, bool by_study,
                                     const std::set<std::string>& people) {
  ParticipantsTable out;
  out.study = study;
  out.n = people.size();
  const std::size_t cp = participants.column("participant");
  const auto cs = by_study ? participants.find_column("study") : std::nullopt;
  std::map<std::string, std::size_t> row_of;
  std::vector<std::size_t> rows;
  for (std::size_t r = 0; r < participants.num_rows(); ++r) {
    if (cs && participants.at(r, *cs) != study) continue;
    const std::string& id = participants.at(r, cp);
    if (!people.count(id)) continue;
    const auto [it, added] = row_of.emplace(id, r);
    if (!added) {
      throw stats::DataError(participants.where(r, cp) + ": participant '" + id + "' appears twice (also " +
                             participants.where(it->second) + ")");
    }
    rows.push_back(r);
  }
  if (rows.size() < people.size()) {
    out.notes.push_back(std::to_string(people.size() - rows.size()) +
                        " participant(s) with a mission have no row in participants.csv.");
  }
  const auto [begin, end] = questionnaire_columns(participants);
  std::vector<Characteristic> first, rest;
  for (std::size_t c = begin; c < end; ++c) {
    auto ch = characteristic(participants, c, rows);
    (ch.column == kAge || ch.column == kGender ? first : rest).push_back(std::move(ch));
  }
  std::sort(first.begin(), first.end(), [](const auto& a, const auto& b) { return a.column < b.column; });
  out.rows = std::move(first);
  for (auto& ch : rest) out.rows.push_back(std::move(ch));
  // The participants per version of the study's texts (a server export's study_version), by version.
  if (const auto cv = participants.find_column("study_version")) {
    Characteristic v;
    v.column = "study_version", v.label = "Study version", v.kind = Characteristic::Kind::categorical;
    std::map<int, std::size_t> counts;
    for (const std::size_t r : rows) {
      if (participants.is_missing(r, *cv)) continue;
      const auto version = stats::parse_double(participants.at(r, *cv));
      if (!version || *version < 1 || *version != std::floor(*version) || *version > 1e9) {
        throw stats::DataError(participants.where(r, *cv) + ": '" + participants.at(r, *cv) +
                               "' is not a study version (an integer from 1)");
      }
      ++counts[static_cast<int>(*version)];
      ++v.n;
    }
    for (const auto& [version, count] : counts) v.counts.emplace_back(std::to_string(version), count);
    out.rows.push_back(std::move(v));
  }
  return out;
}

std::string participants_sentence(const ParticipantsTable& t) {
  std::string s = "N = " + std::to_string(t.n);
  for (const auto& c : t.rows) {
    if (c.column == kAge && c.kind == Characteristic::Kind::numeric && c.n > 0) s += "; age " + summary_text(c);
    if (c.column == kGender && c.kind == Characteristic::Kind::categorical) s += "; gender: " + summary_text(c);
  }
  return s;
}

stats::TextTable participants_text_table(const ParticipantsTable& t) {
  stats::TextTable out;
  out.caption = "Participants. " + t.study + ": N = " + std::to_string(t.n);
  out.header = {"Characteristic", "n", "Summary"};
  out.align = "lrl";
  for (const auto& c : t.rows) out.rows.push_back({c.label, std::to_string(c.n), summary_text(c)});
  out.notes = {
      "Participants with at least one mission in missions.csv, the selection of Table 1 (the exports leave out "
      "pilot and excluded participants). Numbers: mean ± SD (n − 1) and range; texts: count of each answer, most "
      "frequent first; free text (more than half of the answers distinct and more than 10 distinct): not listed."};
  for (const auto& n : t.notes) out.notes.push_back(n);
  return out;
}

std::string participants_csv(const std::vector<ParticipantsTable>& tables) {
  stats::TextTable csv;
  csv.header = {"study", "column", "label", "kind", "n", "mean", "sd", "min", "max", "value", "count"};
  for (const auto& t : tables) {
    csv.rows.push_back({t.study, "", "N", "participants", std::to_string(t.n), "", "", "", "", "", ""});
    for (const auto& c : t.rows) {
      const std::vector<std::string> head = {t.study, c.column, c.label, kind_name(c.kind), std::to_string(c.n)};
      if (c.kind == Characteristic::Kind::categorical) {
        for (const auto& [value, count] : c.counts) {
          auto row = head;
          row.insert(row.end(), {"", "", "", "", value, std::to_string(count)});
          csv.rows.push_back(row);
        }
        continue;
      }
      auto row = head;
      if (c.kind == Characteristic::Kind::numeric && c.n > 0) {
        row.insert(row.end(), {plain(c.mean), plain(std::isfinite(c.sd) ? stats::Value(c.sd) : std::nullopt),
                               plain(c.min), plain(c.max), "", ""});
      } else {
        row.resize(csv.header.size());
      }
      csv.rows.push_back(row);
    }
  }
  return stats::to_csv(csv);
}

}  // namespace tava::report::detail
