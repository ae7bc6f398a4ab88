-- 006: the weights a participant stated before a mission, one per objective of the study's task (issue 13): a JSON
-- list of numbers in the task's objective order, summing to 1. NULL: [preference_health, 1 − preference_health]
-- (the paper's two objectives, and every mission stored before this migration).
ALTER TABLE missions ADD COLUMN preference_weights TEXT;
