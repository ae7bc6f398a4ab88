// `tava migrate --db PATH|URL`: applies the numbered migrations of libs/store/sql/ (SQLite) or
// libs/store/sql/postgres/ (PostgreSQL) that the database has not seen, and prints the schema version.
// `tava serve` migrates at start too; this command lets a deployment migrate once before starting several
// servers on one PostgreSQL database (they also cope with starting at once: migrations take an advisory lock).
#include <filesystem>
#include <iostream>

#include "cli.hpp"
#include "tava/core/error.hpp"
#include "tava/store/open_store.hpp"
#include "tava/study/files.hpp"

namespace tava::cli {

void add_migrate_command(CLI::App& app) {
  struct Options {
    std::string db;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "migrate", "apply the database migrations (SQLite file or postgresql:// URL) and print the schema version");
  cmd->add_option("--db", opt->db, "SQLite database file, or postgresql://USER@HOST:PORT/DB")->required();
  cmd->add_flag("--json", opt->json, "print JSON");
  cmd->callback([opt] {
    const bool postgres = store::is_postgres_url(opt->db);
    if (!postgres) {
      const std::filesystem::path db(opt->db);
      if (db.has_parent_path()) {
        study::create_folder(db.parent_path());
      }
    }
    store::open_store(opt->db);  // opening applies what is missing
    const std::string where = store::redacted(opt->db);
    emit(opt->json,
         {{"db", where}, {"backend", postgres ? "postgresql" : "sqlite"}, {"schema_version", store::schema_version()}},
         [&] {
           std::cout << "tava migrate: " << where << " (" << (postgres ? "PostgreSQL" : "SQLite") << ") is at schema "
                     << store::schema_version() << "\n";
         });
  });
}

}  // namespace tava::cli
