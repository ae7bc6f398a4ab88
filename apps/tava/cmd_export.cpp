// `tava export --db DB --study NAME --out DIR`: the whole study as one package (libs/server package.hpp) from its
// database, the files of `GET /api/admin/export/package.zip` unzipped: every CSV, the stored study definitions,
// datapackage.json, dataset_description.json, run.json and a README.
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/server/package.hpp"
#include "tava/store/open_store.hpp"
#include "tava/study/files.hpp"
#include "tava/study/study.hpp"

namespace fs = std::filesystem;

namespace tava::cli {

void add_export_command(CLI::App& app) {
  struct Options {
    std::string db, study, out, include;
    bool pilot = false, excluded = false, json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("export",
                                 "write a study's data as one package: its CSVs, study definitions, datapackage.json, "
                                 "dataset_description.json, run.json and a README (docs/data.md)");
  cmd->add_option("--db", opt->db, "the study's database: a SQLite file or postgresql://USER@HOST:PORT/DB")->required();
  cmd->add_option("--study", opt->study, "the study's name (its [study] name)")->required();
  cmd->add_option("--out", opt->out, "the folder to write (created if missing)")->required();
  cmd->add_flag("--pilot", opt->pilot, "the pilot participants instead of the real ones");
  cmd->add_flag("--excluded", opt->excluded,
                "keep the excluded participants' rows in missions, trials, questionnaires");
  cmd->add_option("--include", opt->include,
                  "loadtest: with the load-test participants (tava loadtest's, left out otherwise)");
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    if (!store::is_postgres_url(opt->db) && !fs::exists(opt->db))
      throw InvalidInput("--db: '" + opt->db + "' does not exist");
    // Read-only: nothing is registered or migrated (a running server's database, a read-only file).
    const auto store = store::open_store(opt->db, store::Access::read_only);
    if (store->study_versions(opt->study).empty())
      throw InvalidInput("--study: '" + opt->study + "' is not a study of " + store::redacted(opt->db));
    if (!opt->include.empty() && opt->include != "loadtest")
      throw InvalidInput("--include: '" + opt->include + "' is not loadtest");
    const auto files = server::stored_study_package(
        *store, opt->study, server::PackageOptions{opt->pilot, opt->excluded, opt->include == "loadtest"});
    const fs::path out(opt->out);
    study::create_folder(out);
    nlohmann::json written = nlohmann::json::array();
    for (const auto& f : files) {
      study::write_file_atomic(out / f.path, f.content);
      written.push_back(f.path);
    }
    emit(opt->json, {{"out", out.string()}, {"study", opt->study}, {"files", written}}, [&] {
      std::cout << "tava export: study " << opt->study << " -> " << out.string() << " (" << files.size() << " files)\n";
    });
  });
}

}  // namespace tava::cli
