#include "tava/study/codebook.hpp"

#include <type_traits>

#include "tava/core/error.hpp"
#include "tava/study/files.hpp"

namespace tava::study {

namespace {

std::vector<std::string> split_values(std::string_view values) {
  std::vector<std::string> out;
  while (!values.empty()) {
    const auto bar = values.find('|');
    out.emplace_back(values.substr(0, bar));
    if (bar == std::string_view::npos) break;
    values.remove_prefix(bar + 1);
  }
  return out;
}

std::string replace_all(std::string text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
    text.replace(at, from.size(), to);
  return text;
}

// The paper's per-objective columns whose meaning is not the general one: its time columns hold the time used.
std::optional<FieldDoc> paper_column(const std::string& name) {
  if (name == "time_used_s")
    return FieldDoc{name, "number", "s", "the mission time used (the paper's time objective)", 0, {}, {}, true};
  if (name == "time_s")
    return FieldDoc{name, "number", "s", "the mission time used after the site (the paper's time objective)",
                    0,    {},       {},  true};
  if (name == "end_health")
    return FieldDoc{name, "number", "", "the health left after the mission (start 100)", {}, 100, {}, true};
  if (name == "health")
    return FieldDoc{name, "number", "", "the health left after the site (start 100)", {}, 100, {}, true};
  return std::nullopt;
}

template <class Row>
std::vector<FieldDoc> fields_of(const Schema& schema) {
  std::vector<FieldDoc> out;
  for (const auto& c : columns(Row{})) {
    std::string type;
    bool required = false;
    std::visit(
        [&](auto member) {
          using V = std::decay_t<decltype(Row{}.*member)>;
          if constexpr (std::is_same_v<V, std::string>) {
            type = "string", required = !c.doc.may_be_empty;
          } else if constexpr (std::is_same_v<V, int> || std::is_same_v<V, unsigned long long>) {
            type = "integer", required = true;
          } else if constexpr (std::is_same_v<V, std::optional<int>>) {
            type = "integer";
          } else if constexpr (std::is_same_v<V, double> || std::is_same_v<V, std::vector<double>>) {
            type = "number", required = true;
          } else {
            type = "number";
          }
        },
        c.member);
    if (!c.doc.type.empty()) type = std::string(c.doc.type);
    // A true weight is empty for humans.
    if (c.per == PerObjective::true_weight) required = false;
    FieldDoc f{std::string(c.name), type,          std::string(c.doc.unit),    std::string(c.doc.description),
               c.doc.minimum,       c.doc.maximum, split_values(c.doc.values), required};
    if (c.per == PerObjective::none) {
      out.push_back(std::move(f));
      continue;
    }
    const auto names = column_names(c.per, schema);
    for (std::size_t k = 0; k < names.size(); ++k) {
      if (schema.paper()) {
        if (auto paper = paper_column(names[k])) {
          out.push_back(*paper);
          continue;
        }
      }
      FieldDoc one = f;
      one.name = names[k];
      one.description = replace_all(f.description, "<objective>", schema.objectives()[k]);
      out.push_back(std::move(one));
    }
  }
  return out;
}

FieldDoc text(std::string name, std::string description, std::vector<std::string> values = {}, bool required = true) {
  return {std::move(name), "string", "", std::move(description), {}, {}, std::move(values), required};
}
FieldDoc integer(std::string name, std::string description, std::optional<double> lo = {},
                 std::optional<double> hi = {}, bool required = true) {
  return {std::move(name), "integer", "", std::move(description), lo, hi, {}, required};
}
FieldDoc number(std::string name, std::string description, std::optional<double> lo = {}, std::optional<double> hi = {},
                bool required = true) {
  return {std::move(name), "number", "", std::move(description), lo, hi, {}, required};
}

}  // namespace

TableDoc missions_codebook(const Schema& schema, const std::vector<std::string>& scores) {
  TableDoc t{"missions.csv", "one row per participant × mission (data.md)", fields_of<MissionRow>(schema)};
  for (const auto& s : scores) {
    t.fields.push_back(number(s,
                              "a score of a pre- or post-mission questionnaire of the study (docs/data.md, "
                              "Questionnaires); empty: an item unanswered",
                              {}, {}, false));
  }
  return t;
}

TableDoc trials_codebook(const Schema& schema) {
  return {"trials.csv", "one row per participant × mission × site (data.md)", fields_of<TrialRow>(schema)};
}

TableDoc questionnaires_codebook() {
  return {"questionnaires.csv", "one row per participant × mission × questionnaire item (data.md)",
          fields_of<QuestionnaireRow>({})};
}

TableDoc participants_codebook(const std::vector<ExtraColumn>& extra) {
  TableDoc t{"participants.csv", "one row per participant of the group, excluded participants too (docs/data.md)", {}};
  const auto fixed = fields_of<ParticipantRow>({});
  for (const auto& f : fixed) {
    if (f.name == "flag_fast") {
      for (const auto& e : extra) {
        if (e.score)
          t.fields.push_back(number(e.name,
                                    "a score of a pre-experiment or end questionnaire (docs/data.md); empty: "
                                    "an item unanswered",
                                    {}, {}, false));
        else
          t.fields.push_back(
              text(e.name, "an item of a pre-experiment or end questionnaire: the raw answer", {}, false));
      }
    }
    t.fields.push_back(f);
  }
  return t;
}

TableDoc events_codebook() {
  return {"events.csv", "one row per event of the group's participants, in the order stored (docs/data.md)",
          fields_of<EventRow>({})};
}

TableDoc power_codebook(const std::vector<std::string>& pairs) {
  TableDoc t{"power.csv",
             "the simulated power of the rm-ANOVA per sample size and measure (tava power; docs/stats.md)",
             {integer("participants", "the simulated sample size", 1),
              text("measure", "the Table 1 measure (a missions.csv column)"),
              integer("replications", "the simulated studies of this size", 1),
              number("power", "the share of replications whose omnibus test rejected at α", 0, 1)}};
  for (const auto& p : pairs) {
    t.fields.push_back(
        number("power " + p + " (Bonferroni)",
               "the share of replications whose post-hoc paired t-test of " + p + " rejected at α, Bonferroni-adjusted",
               0, 1));
  }
  return t;
}

TableDoc replications_codebook(std::size_t pairs) {
  TableDoc t{
      "replications.csv",
      "one row per simulated replication × measure: the omnibus test and the post-hoc p values (tava power)",
      {integer("participants", "the simulated sample size", 1), integer("replication", "the replication, 1-based", 1),
       text("measure", "the Table 1 measure (a missions.csv column)"),
       number("F", "the rm-ANOVA's F (`inf`: no error variance; 0: no variation at all)", 0),
       number("p", "the p value used for the decision (Greenhouse–Geisser when corrected; 1: undefined)", 0, 1),
       integer("gg_corrected", "the Greenhouse–Geisser correction was applied (Mauchly's test)", 0, 1)}};
  t.fields.back().values = {"0", "1"};
  for (std::size_t k = 0; k < pairs; ++k) {
    t.fields.push_back(number(
        "p_bonferroni_" + std::to_string(k + 1),
        "the Bonferroni-adjusted p of the " + std::to_string(k + 1) + "-th strategy pair (power.csv's order)", 0, 1));
  }
  return t;
}

TableDoc sweep_codebook(const std::vector<std::string>& keys) {
  TableDoc t{"sweep.csv",
             "one row per sweep cell × measure × strategy: the cell's parameters, the measure's mean and SD and "
             "the rm-ANOVA's median p and power (tava sweep)",
             {integer("cell", "the cell of the grid, 1-based (first key slowest, participants fastest)", 1)}};
  for (const auto& key : keys) {
    std::string meaning = "the cell's value of the study-file key ";
    meaning += key;
    t.fields.push_back(number(key, std::move(meaning)));
  }
  for (auto field :
       {integer("participants", "the simulated sample size", 2),
        integer("replications", "the simulated studies of the cell", 1),
        text("measure", "the Table 1 measure (a missions.csv column)"), text("strategy", "the strategy"),
        integer("n", "the simulated participants behind mean and sd (participants × replications)", 2),
        number("mean", "the measure's mean under the strategy over every simulated participant"),
        number("sd", "the measure's SD (n − 1) under the strategy", 0),
        number("p_median", "the median over replications of the measure's rm-ANOVA p (tava power's p)", 0, 1),
        number("power", "the share of replications whose omnibus test rejected at α", 0, 1)}) {
    t.fields.push_back(std::move(field));
  }
  return t;
}

TableDoc fit_codebook() {
  return {"fit.csv",
          "the calibration's fit: each target cell against the simulation of the fitted study (tava calibrate)",
          {text("measure", "the target's measure (a missions.csv column)"), text("strategy", "the strategy"),
           number("target_mean", "the target table's mean"), number("target_sd", "the target table's SD", 0),
           integer("n", "the target table's participants", 1), number("sim_mean", "the simulated mean"),
           number("sim_sd", "the simulated SD", 0),
           number("z_mean", "(sim_mean − target_mean) / (target_sd / √n): the mean's distance in standard errors"),
           number("z_sd", "the SD's distance in its standard errors")}};
}

TableDoc parameters_codebook() {
  return {"parameters.csv",
          "the fitted parameters (tava calibrate; docs/population.md, Parameters)",
          {text("name", "the parameter (docs/population.md)"), number("value", "the fitted value"),
           number("lo", "the search's lower bound"), number("hi", "the search's upper bound"),
           number("se", "the standard error from the distance's curvature; empty: not identified", 0, {}, false),
           number("start", "where the optimiser started (the base study's value, clamped)")}};
}

TableDoc profiles_codebook() {
  return {"profiles.csv",
          "the distance profile of each fitted parameter around its value (tava calibrate --profile)",
          {text("parameter", "the parameter"), number("value", "the parameter's value, the others at the fit"),
           number("distance", "the calibration distance there", 0)}};
}

TableDoc validation_codebook() {
  return {"validation.csv",
          "each target cell's 95% interval against the simulated mean (tava calibrate --validate)",
          {text("population", "which population was simulated: `default`, `fitted` or `study`"),
           text("measure", "the target's measure"), text("strategy", "the strategy"),
           number("target_mean", "the target table's mean"),
           number("ci_lo", "the lower end of the target mean's 95% interval"),
           number("ci_hi", "the upper end of the target mean's 95% interval"), number("sim_mean", "the simulated mean"),
           text("inside", "the simulated mean lies inside the interval", {"yes", "no"})}};
}

TableDoc report_measures_codebook(const std::string& file, const std::vector<std::string>& strategies) {
  TableDoc t{file,
             file.ends_with("objectives.csv")
                 ? "each objective's outcome and estimated weight per strategy (tava report)"
                 : "Table 1: each measure per strategy with its rm-ANOVA (tava report)",
             {text("study", "the study"), text("measure", "the measure (a missions.csv column)")}};
  for (const auto& s : strategies) {
    t.fields.push_back(number(s + " mean", "the measure's mean under " + s, {}, {}, false));
    t.fields.push_back(number(s + " sd", "the measure's SD (n − 1) under " + s, 0, {}, false));
  }
  t.fields.push_back(integer("n", "the participants with every mission", 0));
  t.fields.push_back(text("correction", "the sphericity correction of the test; empty: untested",
                          {"none", "greenhouse-geisser"}, false));
  t.fields.push_back(number("df1", "the test's numerator degrees of freedom", 0, {}, false));
  t.fields.push_back(number("df2", "the test's denominator degrees of freedom", 0, {}, false));
  t.fields.push_back(number("F", "the rm-ANOVA's F", 0, {}, false));
  t.fields.push_back(number("p", "the test's p value", 0, 1, false));
  t.fields.push_back(number("partial_eta_squared", "the effect size ηp²", 0, 1, false));
  t.fields.push_back(number("partial_eta_squared_ci_lower",
                            "the lower bound of ηp²'s two-sided 90% interval (noncentral F on the test's df)", 0, 1,
                            false));
  t.fields.push_back(
      number("partial_eta_squared_ci_upper", "the upper bound of ηp²'s two-sided 90% interval", 0, 1, false));
  t.fields.push_back(text("mark", "the significance mark: * p < .05, ** p < .01, *** p < .001; empty: p ≥ .05",
                          {"*", "**", "***"}, false));
  return t;
}

TableDoc report_participants_codebook(const std::string& file) {
  return {file,
          "the report's participants table: one row per characteristic (or per answer of a categorical one)",
          {text("study", "the study"),
           text("column", "the participants.csv column summarised; empty: the N row", {}, false),
           text("label", "its label"),
           text("kind", "how it is summarised", {"participants", "numeric", "categorical", "free_text"}),
           integer("n", "the non-empty answers", 0), number("mean", "numeric: the mean", {}, {}, false),
           number("sd", "numeric: the SD (n − 1); empty for n = 1", 0, {}, false),
           number("min", "numeric: the least answer", {}, {}, false),
           number("max", "numeric: the greatest answer", {}, {}, false),
           text("value", "categorical: the answer", {}, false),
           integer("count", "categorical: how many gave it", 0, {}, false)}};
}

std::vector<TableDoc> all_codebooks() {
  return {missions_codebook(),
          trials_codebook(),
          questionnaires_codebook(),
          participants_codebook(),
          events_codebook(),
          power_codebook({"<a> vs <b>"}),
          replications_codebook(1),
          sweep_codebook({"<key>"}),
          fit_codebook(),
          parameters_codebook(),
          profiles_codebook(),
          validation_codebook(),
          report_measures_codebook("report/table1.csv", {"<strategy>"}),
          report_measures_codebook("report/objectives.csv", {"<strategy>"}),
          report_participants_codebook("report/participants.csv")};
}

nlohmann::json datapackage(const std::string& name, const std::vector<TableDoc>& tables,
                           const nlohmann::json& properties) {
  nlohmann::json resources = nlohmann::json::array();
  for (const auto& t : tables) {
    nlohmann::json fields = nlohmann::json::array();
    for (const auto& f : t.fields) {
      nlohmann::json field = {{"name", f.name}, {"type", f.type}, {"description", f.description}};
      if (f.type == "datetime") field["format"] = "any";  // ISO 8601 with milliseconds
      if (!f.unit.empty()) field["unit"] = f.unit;
      nlohmann::json constraints = nlohmann::json::object();
      if (f.required) constraints["required"] = true;
      if (f.minimum)
        constraints["minimum"] =
            f.type == "integer" ? nlohmann::json(static_cast<long long>(*f.minimum)) : nlohmann::json(*f.minimum);
      if (f.maximum)
        constraints["maximum"] =
            f.type == "integer" ? nlohmann::json(static_cast<long long>(*f.maximum)) : nlohmann::json(*f.maximum);
      if (!f.values.empty()) {
        nlohmann::json values = nlohmann::json::array();
        for (const auto& v : f.values) {
          if (f.type == "integer")
            values.push_back(std::stoll(v));
          else
            values.push_back(v);
        }
        constraints["enum"] = values;
      }
      if (!constraints.empty()) field["constraints"] = constraints;
      fields.push_back(field);
    }
    std::string resource = t.file.substr(0, t.file.rfind('.'));
    nlohmann::json r = {{"name", resource},
                        {"path", t.file},
                        {"profile", "tabular-data-resource"},
                        {"format", "csv"},
                        {"mediatype", "text/csv"},
                        {"encoding", "utf-8"},
                        {"description", t.description},
                        {"schema", {{"fields", fields}, {"missingValues", {""}}}}};
    resources.push_back(r);
  }
  nlohmann::json out = {{"profile", "tabular-data-package"}, {"name", name}};
  for (const auto& [key, value] : properties.items()) out[key] = value;
  out["resources"] = resources;
  return out;
}

void write_datapackage(const std::string& dir, const std::string& name, const std::vector<TableDoc>& tables,
                       const nlohmann::json& properties) {
  write_file_atomic(std::filesystem::path(dir) / "datapackage.json",
                    datapackage(name, tables, properties).dump(2) + "\n");
}

namespace {

std::string cell(std::string text) {
  return replace_all(std::move(text), "|", "\\|");
}

std::string number_text(double v) {
  std::string out;
  append_number(out, v);
  return out;
}

}  // namespace

std::string codebook_markdown(const TableDoc& t) {
  std::string md = "| column | type | unit | allowed | meaning |\n|---|---|---|---|---|\n";
  for (const auto& f : t.fields) {
    std::string allowed;
    if (!f.values.empty()) {
      for (const auto& v : f.values) allowed += (allowed.empty() ? "" : ", ") + ("`" + v + "`");
    } else if (f.minimum || f.maximum) {
      if (f.minimum && f.maximum)
        allowed = number_text(*f.minimum) + " … " + number_text(*f.maximum);
      else
        allowed = f.minimum ? "≥ " + number_text(*f.minimum) : "≤ " + number_text(*f.maximum);
    }
    if (!f.required) allowed += allowed.empty() ? "may be empty" : "; may be empty";
    md += "| `" + cell(f.name) + "` | " + f.type + " | " + f.unit + " | " + cell(allowed) + " | " +
          cell(f.description) + " |\n";
  }
  return md;
}

std::string update_codebook_blocks(const std::string& text, const std::vector<TableDoc>& tables) {
  static const std::string open = "<!-- codebook ", close = "<!-- /codebook -->";
  std::string out;
  std::size_t at = 0;
  while (true) {
    const auto start = text.find(open, at);
    if (start == std::string::npos) break;
    const auto name_end = text.find(" -->", start);
    if (name_end == std::string::npos) throw InvalidInput("codebook block: '" + open + "' without ' -->'");
    const std::string file = text.substr(start + open.size(), name_end - start - open.size());
    const auto end = text.find(close, name_end);
    if (end == std::string::npos) throw InvalidInput("codebook block " + file + ": no '" + close + "'");
    const TableDoc* table = nullptr;
    for (const auto& t : tables) {
      if (t.file == file) table = &t;
    }
    if (!table) throw InvalidInput("codebook block " + file + ": no such file in the codebook");
    out += text.substr(at, name_end + 4 - at);
    out += '\n';
    out += codebook_markdown(*table);
    out += close;
    at = end + close.size();
  }
  out += text.substr(at);
  return out;
}

}  // namespace tava::study
