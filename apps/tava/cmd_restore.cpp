// `tava restore --from BACKUP --db PATH|URL`: the database made the state of a backup of `tava backup`, with the
// server stopped (SQLite: integrity checked before and after, a crash's stale -wal/-shm removed; PostgreSQL:
// pg_restore). docs/deploy.md.
#include <iostream>

#include "cli.hpp"
#include "tava/store/backup.hpp"

namespace tava::cli {

void add_restore_command(CLI::App& app) {
  add_db_file_command(app,
                      {"restore", "make the study's database a backup of tava backup (the server stopped)",
                       "SQLite database file to replace, or postgresql://USER@HOST:PORT/DB (pg_restore)", "--from",
                       "the backup file (tava backup --out)"},
                      [](const DbFileOptions& opt) {
                        const store::RestoreResult r = store::restore(opt.file, opt.db);
                        emit(opt.json,
                             {{"db", r.db},
                              {"from", r.from},
                              {"backend", r.backend},
                              {"integrity_before", r.integrity_before},
                              {"integrity_after", r.integrity_after},
                              {"removed", r.removed},
                              {"participants", r.participants},
                              {"trials", r.trials},
                              {"seconds", r.seconds}},
                             [&] {
                               std::cout << "tava restore: " << r.from << " -> " << r.db << " (" << r.seconds
                                         << " s; backup " << r.integrity_before << ", restored " << r.integrity_after;
                               if (r.backend == "sqlite") {
                                 std::cout << "; " << r.participants << " participants, " << r.trials << " trial rows";
                               }
                               std::cout << ")\n";
                               for (const auto& f : r.removed) std::cout << "removed the stale " << f << "\n";
                               std::cout << "start the server on it: tava serve --db " << r.db << " …"
                                         << (r.backend == "postgresql" ? " (after tava migrate --db URL)" : "") << "\n";
                             });
                      });
}

}  // namespace tava::cli
