// One recommendation of the trust-aware robot (the same question as `tava solve --sites-left 1 --after-scan 0.3
// --theta 3,2,1,3 --robot-health-weight 0.8 --kappa 0`): one site left, a scan of 0.3, the robot optimizing
// health 0.8 against time 0.2. By hand (model.md §5, κ = 0): Q(alone) = −2.32, Q(armored robot) = −2.08.
#include <cstdio>

#include "tava/core/queries.hpp"
#include "tava/core/version.hpp"

int main() {
  const tava::Scenario scenario = tava::search_and_threat_with_costs(10.0, 10.0);
  tava::ModelConfig model;
  model.kappa = 0.0;
  tava::SiteQuery query;
  query.sites_left = 1;
  query.after_scan = 0.3;
  query.robot_health_weight = 0.8;
  query.theta = tava::TrustParams{3.0, 2.0, 1.0, 3.0};
  const tava::MdpSolution s = tava::solve_site(scenario, model, query);
  std::printf("%.*s: recommendation %d, Q = (%.4f, %.4f), trust %.4f\n", static_cast<int>(tava::kToolName.size()),
              tava::kToolName.data(), s.recommendation, s.q[0], s.q[1], s.trust);
  return 0;
}
