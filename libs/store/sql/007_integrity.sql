-- 007: the participant flow's integrity (issue 23; docs/api.md, "Waits and tabs").
-- The newest page load of each participant (its tab id; every answer carrying another is refused) and how many
-- answers were refused because they came from an older tab (participants.csv tab_conflicts).
ALTER TABLE participants ADD COLUMN tab TEXT;
ALTER TABLE participants ADD COLUMN tab_conflicts INTEGER NOT NULL DEFAULT 0;
-- When the real wait of a site's chosen action ends (server clock, ms since the Unix epoch): the trust report
-- is refused until then. NULL: no wait (and every site stored before this migration).
ALTER TABLE trials ADD COLUMN wait_ends_ms INTEGER;
