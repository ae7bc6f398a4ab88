// Backups while a study runs (`tava backup`): a consistent copy of the database that the server can start from.
#pragma once

#include <cstdint>
#include <string>

namespace tava::store {

struct BackupResult {
  std::string out;      // the file written
  std::string backend;  // "sqlite" or "postgresql"
  std::int64_t bytes = 0;
  std::string integrity;           // SQLite: the answer of PRAGMA integrity_check ("ok"); PostgreSQL: pg_dump's exit
  std::int64_t participants = -1;  // rows in the copy (SQLite; -1 for PostgreSQL: read them after pg_restore)
  std::int64_t trials = -1;
  double seconds = 0.0;
};

// SQLite: SQLite's online backup API copies every page of `db` in one read transaction (a consistent snapshot:
// answers keep being stored meanwhile, the WAL lets the writer go on) into `out`.partial, which is then switched
// to a self-contained rollback-journal file, checked with PRAGMA integrity_check, synced and renamed to `out`.
// `tava serve --db out` starts from it. PostgreSQL (a postgresql:// URL): `pg_dump --format=custom` of the
// database into `out` the same way (restore with pg_restore, then tava migrate / serve).
// `out` must not exist (InvalidInput); a failed copy leaves no `out` (StoreError, exit 74).
BackupResult backup(const std::string& db, const std::string& out);

}  // namespace tava::store
