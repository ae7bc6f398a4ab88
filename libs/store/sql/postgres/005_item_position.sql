-- 005: the place each questionnaire item was shown at (1-based; a questionnaire of the study file may draw its
-- item order per participant: questionnaires.csv's `position`, docs/questionnaires.md). 0: not recorded (the
-- answers stored before this migration, and the preference slider).
ALTER TABLE questionnaire_items ADD COLUMN position INTEGER NOT NULL DEFAULT 0 CHECK (position >= 0);
