-- 006: tasks of m objectives and n actions (issue 13; docs/scenarios.md).
-- The weights a participant stated before a mission, one per objective of the study's task: a JSON list of
-- numbers in the task's objective order, summing to 1. NULL: [preference_health, 1 − preference_health] (the
-- paper's two objectives, and every mission stored before this migration).
ALTER TABLE missions ADD COLUMN preference_weights TEXT;

-- A site's action is one of the task's n actions (0..n−1; the study validates the upper bound): the trials
-- table again, as in 002, with `action >= 0` for 001's `action IN (0, 1)`. Same columns and rows.
CREATE TABLE trials_006 (
  participant    TEXT NOT NULL REFERENCES participants(id),
  mission        INTEGER NOT NULL,
  site           INTEGER NOT NULL CHECK (site >= 1),
  after_scan     REAL NOT NULL,
  recommendation INTEGER NOT NULL,
  action         INTEGER NOT NULL CHECK (action >= 0),
  threat         INTEGER NOT NULL CHECK (threat IN (0, 1)),
  decision_ms    REAL,
  chosen_at      TEXT NOT NULL,
  trust_report   REAL,                    -- NULL until the trust slider is submitted
  record         TEXT,                    -- JSON of the robot's update after the site (data.md trials columns)
  reported_at    TEXT,
  PRIMARY KEY (participant, mission, site),
  FOREIGN KEY (participant, mission) REFERENCES missions(participant, position)
) WITHOUT ROWID;
INSERT INTO trials_006 SELECT participant, mission, site, after_scan, recommendation, action, threat, decision_ms,
  chosen_at, trust_report, record, reported_at FROM trials;
DROP TABLE trials;
ALTER TABLE trials_006 RENAME TO trials;
