-- 010 (PostgreSQL): the same as ../010_accounts.sql — admin accounts (role, Argon2id password hash), their
-- sessions (SHA-256 of the cookie) and the audit log of every admin write.

CREATE TABLE accounts (
  name             TEXT PRIMARY KEY,
  role             TEXT NOT NULL CHECK (role IN ('owner', 'researcher', 'viewer')),
  password_hash    TEXT NOT NULL,
  must_change      INTEGER NOT NULL,
  created_at       TEXT NOT NULL,
  password_set_at  TEXT NOT NULL
);

CREATE TABLE admin_sessions (
  hash        TEXT PRIMARY KEY,
  account     TEXT,
  created_at  TEXT NOT NULL,
  expires_ms  BIGINT NOT NULL
);
CREATE INDEX admin_sessions_by_account ON admin_sessions (account);

CREATE TABLE audit_log (
  seq     BIGSERIAL PRIMARY KEY,
  at      TEXT NOT NULL,
  actor   TEXT NOT NULL,
  client  TEXT NOT NULL,
  action  TEXT NOT NULL,
  detail  TEXT NOT NULL,
  status  INTEGER NOT NULL
);
