-- 003: credentials — agent keys and pilot links, stored as the SHA-256 of the secret (the secret itself is shown
-- once, when it is made, and never stored) — which credential made each agent and enrolled each pilot
-- participant, and recruitment keys in their canonical form: the case-folded recruitment id, whichever field
-- (PROLIFIC_PID or workerId) carried it, instead of "prolific:<id>" / "mturk:<id>".

CREATE TABLE credentials (
  id          TEXT PRIMARY KEY,            -- "k-…" (agent key) / "l-…" (pilot link), random: shown on the admin page
  kind        TEXT NOT NULL CHECK (kind IN ('agent_key', 'pilot_link')),
  study       TEXT NOT NULL REFERENCES studies(id),
  hash        TEXT NOT NULL,               -- SHA-256 of the secret, 64 hex digits
  origin      TEXT NOT NULL CHECK (origin IN ('admin', 'command_line')),
  label       TEXT NOT NULL,
  max_agents  INTEGER,                     -- agent keys: the agents it may make
  max_sites   INTEGER,                     -- agent keys: sites per agent; NULL: the study's N
  created_at  TEXT NOT NULL,
  revoked_at  TEXT,                        -- NULL while valid
  UNIQUE (study, hash)
);

ALTER TABLE agents ADD COLUMN credential TEXT REFERENCES credentials(id);        -- NULL: made before 003
ALTER TABLE participants ADD COLUMN credential TEXT REFERENCES credentials(id);  -- the pilot link, if any
CREATE INDEX agents_by_credential ON agents (credential);
CREATE INDEX participants_by_credential ON participants (credential);

-- Recruitment keys: "prolific:<id>" / "mturk:<id>" → lower(trim(<id>)). Where two old keys of a study fold to
-- the same id (the same person enrolled twice under another case, a space, or the other field: what this
-- migration's service change prevents), the first enrolled participant gets the canonical key and the later
-- ones keep their old prefixed key, so no row is lost and the person is recognised as the first participant.
CREATE TABLE recruitment_keys_003 (seq INTEGER PRIMARY KEY, study TEXT NOT NULL, canonical TEXT NOT NULL);
INSERT INTO recruitment_keys_003 (seq, study, canonical)
  SELECT seq, study, lower(trim(substr(recruitment_key, instr(recruitment_key, ':') + 1))) FROM participants
  WHERE recruitment_key LIKE 'prolific:%' OR recruitment_key LIKE 'mturk:%';
UPDATE participants SET recruitment_key = (SELECT canonical FROM recruitment_keys_003 r WHERE r.seq = participants.seq)
  WHERE seq IN (SELECT r.seq FROM recruitment_keys_003 r WHERE r.canonical <> '' AND NOT EXISTS (
    SELECT 1 FROM recruitment_keys_003 e WHERE e.study = r.study AND e.canonical = r.canonical AND e.seq < r.seq));
DROP TABLE recruitment_keys_003;
