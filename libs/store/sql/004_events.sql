-- 004: the events stream of each participant (events.csv of data.md): what the server saw — a site's prompt
-- first served, a choice, a trust report or another answer stored, a reload — and what the page reported
-- (POST /api/events: screens shown, the tab hidden and visible again, the window's size, the device).
-- Appended only; `seq` numbers a participant's events 1, 2, … in the order they were stored.

CREATE TABLE events (
  participant TEXT NOT NULL REFERENCES participants(id),
  seq         INTEGER NOT NULL CHECK (seq >= 1),
  at          TEXT NOT NULL,              -- when stored (server clock, UTC ISO 8601 with milliseconds)
  client_ms   REAL,                       -- the page's clock: ms since it loaded (performance.now()); NULL: a server event
  mission     INTEGER NOT NULL DEFAULT 0, -- 0: outside a mission
  site        INTEGER NOT NULL DEFAULT 0, -- 0: not at a site
  event       TEXT NOT NULL,              -- shown, choice, trust, answer, reload (server); page, load, … (page)
  detail      TEXT NOT NULL,              -- JSON object
  PRIMARY KEY (participant, seq)
) WITHOUT ROWID;
