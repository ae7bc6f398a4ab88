-- 009: time-outs and load-test participants (issue 25 points 4 and 7; docs/api.md, "Time-outs").
-- A participant's last activity (server clock, ms since the Unix epoch: enrolment and every accepted request of
-- theirs, recorded at most once a second) and when they were timed out (NULL: not timed out; a timed-out
-- participant holds no Latin-square row and no place). Participants stored before 009 were last active at their
-- last stored answer (updated_at; a time that is no ISO 8601 time: never timed out until their next request).
ALTER TABLE participants ADD COLUMN active_ms BIGINT;
ALTER TABLE participants ADD COLUMN timed_out_ms BIGINT;
UPDATE participants SET active_ms = CAST(EXTRACT(EPOCH FROM updated_at::timestamptz) * 1000 AS BIGINT)
  WHERE updated_at ~ '^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}';
-- Who took part: 'human' (pilot participants too: participants.pilot says so) or 'loadtest' (tava loadtest,
-- enrolled with the admin credential; left out of the exports unless asked for).
ALTER TABLE participants ADD COLUMN source TEXT NOT NULL DEFAULT 'human' CHECK (source IN ('human', 'loadtest'));
