-- 004 (PostgreSQL): the same as ../004_events.sql — the events stream of each participant, appended only,
-- `seq` numbering a participant's events 1, 2, … in the order they were stored.

CREATE TABLE events (
  participant TEXT NOT NULL REFERENCES participants(id),
  seq         BIGINT NOT NULL CHECK (seq >= 1),
  at          TEXT NOT NULL,
  client_ms   DOUBLE PRECISION,
  mission     INTEGER NOT NULL DEFAULT 0,
  site        INTEGER NOT NULL DEFAULT 0,
  event       TEXT NOT NULL,
  detail      TEXT NOT NULL,
  PRIMARY KEY (participant, seq)
);
