// `tava backup --db PATH|URL --out FILE`: a consistent copy of the study's database while the server runs
// (SQLite's online backup API, checked with PRAGMA integrity_check; PostgreSQL through pg_dump). docs/deploy.md.
#include <iostream>

#include "cli.hpp"
#include "tava/store/backup.hpp"
#include "tava/store/open_store.hpp"

namespace tava::cli {

void add_backup_command(CLI::App& app) {
  add_db_file_command(app,
                      {"backup", "copy the study's database while the server runs (a file tava serve can start from)",
                       "SQLite database file, or postgresql://USER@HOST:PORT/DB (uses pg_dump)", "--out",
                       "the backup file to write (must not exist)"},
                      [](const DbFileOptions& opt) {
                        const store::BackupResult r = store::backup(opt.db, opt.file);
                        emit(opt.json,
                             {{"db", store::redacted(opt.db)},
                              {"out", r.out},
                              {"backend", r.backend},
                              {"bytes", r.bytes},
                              {"integrity", r.integrity},
                              {"participants", r.participants},
                              {"trials", r.trials},
                              {"seconds", r.seconds}},
                             [&] {
                               std::cout << "tava backup: " << store::redacted(opt.db) << " -> " << r.out << " ("
                                         << r.bytes << " bytes, " << r.seconds << " s; " << r.integrity;
                               if (r.backend == "sqlite") {
                                 std::cout << "; " << r.participants << " participants, " << r.trials
                                           << " trial rows)\n"
                                           << "start from it: tava serve --db " << r.out << " …\n";
                               } else {
                                 std::cout << ")\nrestore: pg_restore --no-owner --dbname=URL " << r.out
                                           << ", then tava migrate --db URL\n";
                               }
                             });
                      });
}

}  // namespace tava::cli
