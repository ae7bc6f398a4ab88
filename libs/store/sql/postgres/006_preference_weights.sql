-- 006: tasks of m objectives and n actions (issue 13; docs/scenarios.md).
-- The weights a participant stated before a mission, one per objective of the study's task: a JSON list of
-- numbers in the task's objective order, summing to 1. NULL: [preference_health, 1 − preference_health] (the
-- paper's two objectives, and every mission stored before this migration).
ALTER TABLE missions ADD COLUMN preference_weights TEXT;

-- A site's action is one of the task's n actions (0..n−1; the study validates the upper bound).
ALTER TABLE trials DROP CONSTRAINT trials_action_check;
ALTER TABLE trials ADD CONSTRAINT trials_action_check CHECK (action >= 0);
