-- 010: admin accounts instead of one shared token — accounts with a role and an Argon2id password hash
-- (libsodium's crypto_pwhash_str text; the password itself is never stored), their sessions (the SHA-256 of the
-- session cookie, never the cookie), and the audit log of every admin write (who, what, when).

CREATE TABLE accounts (
  name             TEXT PRIMARY KEY,
  role             TEXT NOT NULL CHECK (role IN ('owner', 'researcher', 'viewer')),
  password_hash    TEXT NOT NULL,            -- crypto_pwhash_str (Argon2id, "$argon2id$v=19$…")
  must_change      INTEGER NOT NULL,         -- 1: a one-time password (tava accounts add/reset): change at login
  created_at       TEXT NOT NULL,
  password_set_at  TEXT NOT NULL
);

CREATE TABLE admin_sessions (
  hash        TEXT PRIMARY KEY,              -- SHA-256 of the cookie value, 64 hex digits
  account     TEXT,                          -- NULL: the admin token or the one-time login link (owner rights)
  created_at  TEXT NOT NULL,
  expires_ms  INTEGER NOT NULL               -- ms since 1970 (UTC): refused from then on
);
CREATE INDEX admin_sessions_by_account ON admin_sessions (account);

CREATE TABLE audit_log (
  seq     INTEGER PRIMARY KEY,               -- in the order written
  at      TEXT NOT NULL,
  actor   TEXT NOT NULL,                     -- an account's name, "admin-token" or "login-link"
  client  TEXT NOT NULL,                     -- the client's address
  action  TEXT NOT NULL,                     -- "POST /api/admin/participants/P7/exclude"
  detail  TEXT NOT NULL,                     -- the request body (JSON), or "" where it holds a password
  status  INTEGER NOT NULL                   -- the reply's HTTP status
);
