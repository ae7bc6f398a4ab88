// Admin::package: the whole study as one package (package.hpp; docs/data.md, "The study package").
#include <chrono>
#include <set>

#include "tava/core/version.hpp"
#include "tava/server/admin.hpp"
#include "tava/server/credentials.hpp"
#include "tava/server/event_hub.hpp"
#include "tava/server/protect.hpp"
#include "tava/server/questionnaires.hpp"
#include "tava/server/token_index.hpp"
#include "tava/study/codebook.hpp"
#include "tava/study/study.hpp"
#include "utc_time.hpp"

namespace tava::server {

namespace {

// The records of a CSV text (data.md's quoting: a quoted cell may hold '\n'), the header left out.
std::size_t csv_records(const std::string& csv) {
  std::size_t lines = 0;
  bool quoted = false;
  for (char c : csv) {
    if (c == '"')
      quoted = !quoted;
    else if (c == '\n' && !quoted)
      ++lines;
  }
  return lines > 0 ? lines - 1 : 0;
}

// schema.org Dataset (Psych-DS's dataset_description.json): name, description, variableMeasured from the codebook.
Json dataset_description(const study::Study& st, const std::vector<study::TableDoc>& tables, const std::string& at) {
  Json variables = Json::array();
  std::set<std::string> seen;
  for (const auto& t : tables) {
    for (const auto& f : t.fields) {
      if (!seen.insert(f.name).second) continue;
      Json v = {{"@type", "PropertyValue"}, {"name", f.name}, {"description", f.description}};
      if (!f.unit.empty()) v["unitText"] = f.unit;
      if (f.minimum) v["minValue"] = *f.minimum;
      if (f.maximum) v["maxValue"] = *f.maximum;
      variables.push_back(v);
    }
  }
  Json distribution = Json::array();
  for (const auto& t : tables)
    distribution.push_back({{"@type", "DataDownload"}, {"contentUrl", t.file}, {"encodingFormat", "text/csv"}});
  return {
      {"@context", "https://schema.org/"},
      {"@type", "Dataset"},
      {"name", "tava study " + st.name},
      {"description", st.description.empty() ? "The data of the tava study " + st.name +
                                                   ": trust-aware recommendations of a robot (Bhat et al., HRI 2024)"
                                             : st.description},
      {"dateCreated", at},
      {"creator", {{"@type", "SoftwareApplication"}, {"name", "tava"}, {"softwareVersion", std::string(kVersion)}}},
      {"variableMeasured", variables},
      {"distribution", distribution}};
}

}  // namespace

std::vector<PackageFile> Admin::package(const PackageOptions& options) {
  time_out_silent();
  const study::Study& st = experiment_.study();
  const study::Schema schema(*experiment_.scenario());
  std::vector<PackageFile> files;
  for (const char* name : {"missions.csv", "trials.csv", "questionnaires.csv"})
    files.push_back({name, export_locked(name, options.pilot, options.excluded, options.loadtest)});
  files.push_back({"participants.csv", participants_csv(options.pilot, options.loadtest)});
  files.push_back({"events.csv", export_locked("events.csv", options.pilot, false, options.loadtest)});

  std::set<std::string> scores;
  for (const auto& q : st.questionnaires)
    for (const auto& s : q.scores) scores.insert(q.column(s));
  std::vector<study::ExtraColumn> extra;
  for (const auto& c : participant_columns(st)) extra.push_back({c, scores.count(c) > 0});
  const std::vector<study::TableDoc> tables = {study::missions_codebook(schema, mission_score_columns(st)),
                                               study::trials_codebook(schema), study::questionnaires_codebook(),
                                               study::participants_codebook(extra), study::events_codebook()};

  const std::string at = utc_now();
  // The stored definitions, oldest first: the newest is study.toml (what `tava report` reads), the older ones
  // study-v<k>.toml.
  Json versions = Json::array();
  const auto stored = store_.study_versions(st.name);
  for (std::size_t k = 0; k < stored.size(); ++k) {
    const bool newest = k + 1 == stored.size();
    const std::string file = newest ? "study.toml" : "study-v" + std::to_string(k + 1) + ".toml";
    files.push_back({file, stored[k].definition});
    versions.push_back({{"version", k + 1},
                        {"file", file},
                        {"created_at", stored[k].created_at},
                        {"sha256", sha256_hex(stored[k].definition)}});
  }
  std::size_t rows[5] = {0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < 5; ++i) rows[i] = csv_records(files[i].content);
  const Json run = {{"tool", std::string(kToolName)},
                    {"version", std::string(kVersion)},
                    {"commit", build_commit()},
                    {"kind", "export"},
                    {"exported_at", at},
                    {"study", st.name},
                    {"pilot", options.pilot},
                    {"excluded", options.excluded},
                    {"study_versions", versions},
                    {"rows",
                     {{"missions.csv", rows[0]},
                      {"trials.csv", rows[1]},
                      {"questionnaires.csv", rows[2]},
                      {"participants.csv", rows[3]},
                      {"events.csv", rows[4]}}}};
  files.push_back({"datapackage.json", study::datapackage(st.name, tables,
                                                          {{"title", "tava study " + st.name},
                                                           {"created", at},
                                                           {"version", std::to_string(stored.size())}})
                                               .dump(2) +
                                           "\n"});
  files.push_back({"dataset_description.json", dataset_description(st, tables, at).dump(2) + "\n"});
  files.push_back({"run.json", run.dump(2) + "\n"});
  std::string readme = "# tava study " + st.name + "\n\nExported " + at + " by " + std::string(kToolName) +
                       " (commit " + build_commit() + ") from the study's database: " +
                       (options.pilot ? "the pilot participants" : "the real participants (not the pilots)") +
                       (options.excluded ? ", excluded participants included" : ", excluded participants left out") +
                       " (participants.csv and events.csv list every participant of the group, excluded ones too).\n\n"
                       "| file | rows | content |\n|---|---|---|\n";
  for (std::size_t i = 0; i < 5; ++i)
    readme += "| " + tables[i].file + " | " + std::to_string(rows[i]) + " | " + tables[i].description + " |\n";
  readme +=
      "| study.toml | | the study definition the data were collected with (older stored versions: study-v<k>.toml) |\n"
      "| datapackage.json | | Frictionless Data Package: a Table Schema (type, unit, range, description) per CSV |\n"
      "| dataset_description.json | | schema.org Dataset (Psych-DS): name, description, variables |\n"
      "| run.json | | the tava version and commit, the time of export, the study versions' SHA-256 |\n\n"
      "The codebook of every column is datapackage.json's (and tava's docs/data.md). An empty cell is a missing "
      "value; a text cell that starts with `'` had one added so that a spreadsheet does not run it as a formula "
      "(take one leading `'` off). Analyse it with `tava report --data .` or, in Python, `tava.read_study(\".\")`.\n";
  files.push_back({"README.md", readme});
  return files;
}

std::vector<PackageFile> stored_study_package(store::TrialStore& store, const std::string& name,
                                              const PackageOptions& options) {
  const auto versions = store.study_versions(name);
  if (versions.empty()) throw InvalidInput("study '" + name + "': not in this database");
  const study::Experiment experiment(
      study::parse_study(versions.back().definition, "the stored definition of " + name));
  // The parts of a Service that Admin::package reads; none of them writes (no agent keys to store, no time-outs).
  ServiceOptions service_options;
  service_options.time_outs = false;
  EventHub events;
  Credentials credentials(store, name, experiment.study().sites, service_options);
  Admin admin(experiment, store, service_options, events, credentials, random_token());
  return admin.package(options);
}

}  // namespace tava::server
