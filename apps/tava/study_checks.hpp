// The checks `tava serve` and `tava simulate --print-study` print about a study before it is run with people
// (issue 23): its expected duration from its own definition (libs/study's duration.hpp, with the actions'
// shares of a simulated population) and the warnings of study_warnings (empty contact or ethics approval, a
// consent stating another duration).
#pragma once

#include <ostream>
#include <vector>

#include "tava/study/study.hpp"

namespace tava::cli {

// How often each action of the study's task is chosen by `participants` simulated participants of its own
// population (seed 1; all missions and sites).
std::vector<double> simulated_action_shares(const study::Study& study, int participants = 6);
// "expected duration: …" and one "warning: …" line per warning.
void print_study_checks(std::ostream& out, const study::Study& study);

}  // namespace tava::cli
