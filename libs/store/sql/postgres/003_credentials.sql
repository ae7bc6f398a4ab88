-- 003 (PostgreSQL): the same as ../003_credentials.sql — credentials (agent keys, pilot links) stored as the
-- SHA-256 of the secret, agents.credential and participants.credential, and recruitment keys rewritten to the
-- case-folded recruitment id ("prolific:<id>" / "mturk:<id>" → lower(btrim(<id>)); where two old keys of a study
-- fold to the same id, the first enrolled participant gets it and the later ones keep their old key).

CREATE TABLE credentials (
  id          TEXT PRIMARY KEY,
  kind        TEXT NOT NULL CHECK (kind IN ('agent_key', 'pilot_link')),
  study       TEXT NOT NULL REFERENCES studies(id),
  hash        TEXT NOT NULL,
  origin      TEXT NOT NULL CHECK (origin IN ('admin', 'command_line')),
  label       TEXT NOT NULL,
  max_agents  INTEGER,
  max_sites   INTEGER,
  created_at  TEXT NOT NULL,
  revoked_at  TEXT,
  UNIQUE (study, hash)
);

ALTER TABLE agents ADD COLUMN credential TEXT REFERENCES credentials(id);
ALTER TABLE participants ADD COLUMN credential TEXT REFERENCES credentials(id);
CREATE INDEX agents_by_credential ON agents (credential);
CREATE INDEX participants_by_credential ON participants (credential);

CREATE TABLE recruitment_keys_003 (seq BIGINT PRIMARY KEY, study TEXT NOT NULL, canonical TEXT NOT NULL);
INSERT INTO recruitment_keys_003 (seq, study, canonical)
  SELECT seq, study, lower(btrim(substr(recruitment_key, strpos(recruitment_key, ':') + 1))) FROM participants
  WHERE recruitment_key LIKE 'prolific:%' OR recruitment_key LIKE 'mturk:%';
UPDATE participants SET recruitment_key = r.canonical FROM recruitment_keys_003 r
  WHERE r.seq = participants.seq AND r.canonical <> '' AND NOT EXISTS (
    SELECT 1 FROM recruitment_keys_003 e WHERE e.study = r.study AND e.canonical = r.canonical AND e.seq < r.seq);
DROP TABLE recruitment_keys_003;
