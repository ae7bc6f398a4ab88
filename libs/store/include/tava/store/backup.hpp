// Backups while a study runs (`tava backup`): a consistent copy of the database that the server can start from.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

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

struct RestoreResult {
  std::string db;                // the database restored
  std::string from;              // the backup it was restored from
  std::string backend;           // "sqlite" or "postgresql"
  std::string integrity_before;  // SQLite: PRAGMA integrity_check of the backup; PostgreSQL: pg_restore --list's exit
  std::string integrity_after;   // SQLite: PRAGMA integrity_check of the restored database; PostgreSQL: pg_restore's
  std::vector<std::string> removed;  // the stale files removed beside the database (-wal, -shm, -journal)
  std::int64_t participants = -1;    // rows of the restored database (SQLite; equal to the backup's)
  std::int64_t trials = -1;
  double seconds = 0.0;
};

// `tava restore --from BACKUP --db PATH|URL`: makes `db` the state of a backup of `tava backup`.
// SQLite: refuses (StateError, exit 3) while any process has `db` open (a server: the POSIX locks SQLite holds
// on the database file and its -shm, checked with F_GETLK, name its pid); checks the backup with
// PRAGMA integrity_check (and refuses one with a -wal beside it: a live database, not a backup); removes the
// stale `db`-wal, -shm and -journal a crash of the server left (replayed onto the restored file they would
// corrupt it); copies the backup to `db`.partial, synced, with the old file's owner and mode, renamed over `db`;
// then checks the restored database's integrity and that it holds every participant and trial row of the
// backup (StoreError, exit 74, otherwise). PostgreSQL (a postgresql:// URL): refuses while another client is
// connected to the database (psql, pg_stat_activity); `pg_restore --list` checks the archive, then
// `pg_restore --clean --if-exists --no-owner --single-transaction --exit-on-error` restores it.
RestoreResult restore(const std::string& from, const std::string& db);

}  // namespace tava::store
