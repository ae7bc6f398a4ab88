// The researcher's side of the experiment server (the api layer checks who calls: admin_routes.hpp): the participant
// list (with the fast-answer flag), a participant's trust, exclusion, the exports of data.md (missions.csv, trials.csv,
// questionnaires.csv, participants.csv) and the report of them (libs/report, in memory), and the agent keys and pilot
// links.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "tava/server/credentials.hpp"
#include "tava/server/event_hub.hpp"
#include "tava/server/messages.hpp"
#include "tava/server/package.hpp"
#include "tava/server/results.hpp"
#include "tava/store/trial_store.hpp"
#include "tava/study/experiment.hpp"

namespace tava::server {

// An export produced piece by piece: each call appends the next rows (about kExportPiece bytes; one
// participant's rows are never split) to `out` and returns whether more follow.
using CsvProducer = std::function<bool(std::string& out)>;
inline constexpr std::size_t kExportPiece = 64 << 10;

class Admin {
 public:
  Admin(const study::Experiment& experiment, store::TrialStore& store, const ServiceOptions& options, EventHub& events,
        Credentials& credentials, std::string admin_token);

  [[nodiscard]] const std::string& admin_token() const { return admin_token_; }

  ParticipantList participants();
  TrustHistory trust(const std::string& participant);
  ParticipantSummary exclude(const std::string& participant, bool excluded);
  // A timed-out participant active again (docs/api.md, "Time-outs"); not_found for an unknown id.
  ParticipantSummary restore(const std::string& participant);
  // "missions.csv", "trials.csv", "questionnaires.csv" (non-excluded participants of one group),
  // "participants.csv" or "events.csv" (every participant of the group); not_found otherwise. Produced in
  // pieces: the participant list is read at once, each participant's rows when their piece is produced, so the
  // producer holds one piece; participants.csv alone is built whole. The producer uses this Admin: call it
  // while the service lives.
  // `loadtest`: with the load-test participants (?include=loadtest; left out otherwise).
  CsvProducer export_stream(const std::string& file, bool pilot, bool loadtest = false);
  std::string report(bool pilot, bool loadtest = false);
  // The whole study as one package (package.hpp): its files, in memory (admin_package.cpp).
  std::vector<PackageFile> package(const PackageOptions& options);

  // kind: "agent_key" or "pilot_link" (Credentials).
  CredentialList credentials(const std::string& kind);
  CredentialView create_credential(const std::string& kind, const CredentialInput& input);
  CredentialView revoke_credential(const std::string& kind, const std::string& id);

 private:
  // missions, trials, questionnaires or events; `excluded`: with the excluded participants' rows
  std::string export_locked(const std::string& file, bool pilot, bool excluded = false, bool loadtest = false);
  std::string export_header(const std::string& file) const;  // not_found for an unknown file
  std::vector<store::ParticipantRecord> exported_participants(const std::string& file, bool pilot,
                                                              bool excluded = false, bool loadtest = false);
  void append_rows(std::string& out, const std::string& file, const store::ParticipantRecord& p);
  std::string participants_csv(bool pilot, bool loadtest = false);
  // The study's silent participants timed out now (their status in the list and the exports).
  void time_out_silent();
  // participant id → the median gap between their stored answers (only those with enough answers)
  // Per participant id (those with choices): the median answer gap and the median decision_ms (flag_fast).
  struct Speed {
    std::optional<double> answer_gap_ms, decision_ms;
  };
  std::map<std::string, Speed> speeds();
  [[nodiscard]] bool flag_fast(const Speed& speed) const;

  const study::Experiment& experiment_;
  store::TrialStore& store_;
  const ServiceOptions& options_;
  EventHub& events_;
  Credentials& credentials_;
  std::string admin_token_;
};

}  // namespace tava::server
