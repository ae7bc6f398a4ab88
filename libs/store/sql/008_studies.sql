-- 008: several studies on one server, their lifecycle and their versions (issue 25; docs/api.md, "Studies").
-- A study's state (draft, pilot, live, paused, closed) and where it came from: the command line (served when
-- given there) or the admin page (served again at every start). Studies stored before 008 are live.
ALTER TABLE studies ADD COLUMN state TEXT NOT NULL DEFAULT 'live'
  CHECK (state IN ('draft', 'pilot', 'live', 'paused', 'closed'));
ALTER TABLE studies ADD COLUMN origin TEXT NOT NULL DEFAULT 'command_line' CHECK (origin IN ('command_line', 'admin'));
-- Every definition a study was served with: version 1 is the first (studies.definition); a later one differs
-- from it in participant-facing texts only (the server refuses a change of design).
CREATE TABLE study_versions (
  study       TEXT NOT NULL REFERENCES studies(id),
  version     INTEGER NOT NULL CHECK (version >= 1),
  definition  TEXT NOT NULL,
  created_at  TEXT NOT NULL,
  PRIMARY KEY (study, version)
);
INSERT INTO study_versions (study, version, definition, created_at) SELECT id, 1, definition, created_at FROM studies;
-- The version of the study's texts a participant enrolled with (participants.csv, missions.csv study_version).
ALTER TABLE participants ADD COLUMN study_version INTEGER NOT NULL DEFAULT 1;
