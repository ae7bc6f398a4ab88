# Integration tests of the `tava` command line: exit codes, JSON keys, error messages, no NaN.
# tava_cli_check: tests/support/cli.cmake.
set(THETA --theta 60,30,15,35)

# ---- the commands run and print what they promise -------------------------------------------------------
tava_cli_check(NAME solve.json ARGS solve --after-scan 0.3 ${THETA} --json
               MATCH "\"recommendation\":[01][,}]" "\"q\":\\[-?[0-9.e+-]+,-?[0-9.e+-]+\\]" "\"trust\":0\\.666")
tava_cli_check(NAME solve.human ARGS solve --after-scan 0.3 ${THETA} --sites-left 5
               MATCH "recommendation: [01]" "Q\\(alone\\)" "trust \\(Beta mean\\): 0\\.6667")
# One site, κ = 0, θ = (3, 2, 1, 3), w = 0.8, s = 0.3: Q = (−2.32, −2.08) (core test Mdp.OneSiteIsMyopic).
tava_cli_check(NAME solve.one-site-by-hand
               ARGS solve --sites-left 1 --after-scan 0.3 --theta 3,2,1,3 --robot-health-weight 0.8 --kappa 0 --json
               MATCH "\"q\":\\[-2\\.3199999[0-9]*,-2\\.08[0-9]*\\]|\"q\":\\[-2\\.32[0-9]*,-2\\.0799999[0-9]*\\]|\"q\":\\[-2\\.32,-2\\.08\\]"
                     "\"recommendation\":1")
# Forty sites, s = 0.9, the human modelled with health weight 0.9, the robot optimizing 0.5: Q of each behaviour
# model by backward induction from model.md alone (solve_reference.py, which agrees to every printed digit).
tava_cli_check(NAME solve.three-behaviours.disuse ARGS solve --after-scan 0.9 ${THETA} --behaviour disuse
                    --model-health-weight 0.9 --json
               MATCH "\"behaviour\":\"disuse\"" "\"q\":\\[-41\\.85993471390[0-9]*,-40\\.64359964677[0-9]*\\]"
                     "\"recommendation\":1" "\"trust\":0\\.66666666666[0-9]*")
tava_cli_check(NAME solve.three-behaviours.brd ARGS solve --after-scan 0.9 ${THETA} --behaviour brd
                    --model-health-weight 0.9 --json
               MATCH "\"behaviour\":\"brd\"" "\"q\":\\[-38\\.27412373795[0-9]*,-37\\.52670110517[0-9]*\\]"
                     "\"recommendation\":1")
tava_cli_check(NAME solve.three-behaviours.reverse-psychology ARGS solve --after-scan 0.9 ${THETA}
                    --behaviour reverse-psychology --model-health-weight 0.9 --json
               MATCH "\"behaviour\":\"reverse-psychology\""
                     "\"q\":\\[-37\\.63902125277[0-9]*,-37\\.61749314730[0-9]*\\]" "\"recommendation\":1")
tava_cli_check(NAME irl.json ARGS irl --observe 0,1,0.4,0.5 --observe 1,1,0.6,0.8 --json
               MATCH "\"posterior_mean\":0\\.[0-9]" "\"grid\":\\[0\\.0,0\\.05,[0-9.,]+\\]" "\"posterior\":\\[0\\.[0-9.,e-]+\\]")
# Grid step 0.25, disuse, recommend 0, the human uses the robot, trust 0.4, s = 0.5: all mass on
# w_h ∈ {0.75, 1}, half each, mean 0.875 (core test WeightBelief.OneObservationDisuseByHand).
tava_cli_check(NAME irl.disuse-by-hand ARGS irl --step 0.25 --behaviour disuse --observe 0,1,0.4,0.5 --json
               MATCH "\"posterior\":\\[0\\.0,0\\.0,0\\.0,0\\.5,0\\.5\\]" "\"posterior_mean\":0\\.875[,}]"
                     "\"updated\":true")
# Trust 1 is clipped to 0.99 like a trust report (as in a Session), so a disagreement still updates.
tava_cli_check(NAME irl.trust-clipped ARGS irl --step 0.5 --observe 0,1,1,0.5 --json
               MATCH "\"updated\":true" "\"trust_clip\":\\[0\\.01,0\\.99\\]")
# Disuse: not following means the myopically best action; at scan 0 with w = (0.5, 0.5) (the only point the
# informed prior gives mass on a 0.5 grid) that is "alone", so choosing the robot against a recommendation to
# go alone is impossible: the belief stays as it was.
tava_cli_check(NAME irl.impossible ARGS irl --step 0.5 --prior informed --behaviour disuse --observe 0,1,0.5,0 --json
               MATCH "\"updated\":false" "\"posterior\":\\[0\\.0,1\\.0,0\\.0\\]")
tava_cli_check(NAME irl.human ARGS irl --prior informed --observe 1,0,0.5,0.7
               MATCH "posterior mean health weight: 0\\.[0-9]+" "w_health 1\\.00")
tava_cli_check(NAME fit-trust.json ARGS fit-trust --initial 0.6 --reports 1:0.7,1:0.74,0:0.5,1:0.66 --json
               MATCH "\"alpha0\":" "\"beta0\":" "\"v_s\":" "\"v_f\":" "\"log_likelihood\":-?[0-9]"
                     "\"iterations\":[1-9]" "\"converged\":true")
tava_cli_check(NAME fit-trust.initial-only ARGS fit-trust --initial 0.5 --json MATCH "\"converged\":true")
tava_cli_check(NAME fit-trust.human ARGS fit-trust --initial 0.6 --reports 1:0.7,0:0.4
               MATCH "alpha0 [0-9]" " converged after ")
# Seed 1, six sites, threats at sites 2, 3 and 5 (the * row). Each strategy's totals follow from its rows:
# agreements = sites where R = H; health = 100 − 5 per threat met alone (H = 0); time = 6 × 20 s + 15 s per
# armored robot (H = 1); performance = 0.8 · health % + 0.2 · (100 − time / 1500 s · 100) (model.md section 7,
# preference 0.8, budget 25 min): 0.8 · 90 + 0.2 · 91 = 90.2 and 0.8 · 100 + 0.2 · 89 = 97.8. The learners'
# estimate moves off the prior's 0.5; the aligned robot recommends the robot exactly at the threats.
tava_cli_check(NAME demo.human ARGS demo --sites 6
               MATCH "non-learner +trust 0\\.68 -> 0\\.44 \\(mean 0\\.50\\) +agreements +5/6 +health +90 +time +135 s +performance 90\\.2 +estimated w_health 0\\.50\n  R 000000\n  H 000010\n     \\*\\* \\* \n"
                     "non-adaptive-learner +trust 0\\.68 -> 0\\.44 \\(mean 0\\.50\\) +agreements +5/6 +health +90 +time +135 s +performance 90\\.2 +estimated w_health 0\\.53\n  R 000000\n  H 000010\n"
                     "\nadaptive-learner +trust 0\\.68 -> 0\\.44 \\(mean 0\\.50\\) +agreements +5/6 +health +90 +time +135 s +performance 90\\.2 +estimated w_health 0\\.53\n  R 000000\n  H 000010\n"
                     "aligned +trust 0\\.68 -> 0\\.82 \\(mean 0\\.78\\) +agreements +6/6 +health +100 +time +165 s +performance 97\\.8 +estimated w_health 0\\.50\n  R 011010\n  H 011010\n     \\*\\* \\* ")
tava_cli_check(NAME demo.json ARGS demo --sites 8 --seed 3 --json
               MATCH "\"missions\":\\[{.*}\\]" "\"strategy\":\"adaptive-learner\"" "\"average_trust\":" "\"performance\":")
tava_cli_check(NAME demo.informed ARGS demo --sites 4 --prior informed --health-weight 0 --json MATCH "\"prior\":\"informed\"")
tava_cli_check(NAME version ARGS --version MATCH "tava 0\\.1\\.0")

# ---- bad input: exit code 2 and a message naming the option, the value and the accepted range ----------
tava_cli_check(NAME bad.weight RC 2 ARGS solve --after-scan 0.3 ${THETA} --robot-health-weight 1.2
               MATCH "--robot-health-weight" "1\\.2" "\\[0, 1\\]")
tava_cli_check(NAME bad.model-weight RC 2 ARGS solve --after-scan 0.3 ${THETA} --model-health-weight -0.5
               MATCH "--model-health-weight" "-0\\.5" "\\[0, 1\\]")
tava_cli_check(NAME bad.trust RC 2 ARGS fit-trust --initial -0.1 MATCH "--initial" "-0\\.1" "\\[0, 1\\]")
tava_cli_check(NAME bad.report-trust RC 2 ARGS fit-trust --initial 0.5 --reports 1:1.5
               MATCH "--reports" "1\\.5" "\\[0, 1\\]")
tava_cli_check(NAME bad.report-performance RC 2 ARGS fit-trust --initial 0.5 --reports 2:0.5
               MATCH "--reports" "performance" "2" "\\[0, 1\\]")
tava_cli_check(NAME bad.report-form RC 2 ARGS fit-trust --initial 0.5 --reports 1-0.5 MATCH "--reports" "1-0\\.5" "P:T")
tava_cli_check(NAME bad.nan RC 2 ARGS solve --after-scan nan ${THETA} MATCH "--after-scan" "nan" "\\[0, 1\\]")
tava_cli_check(NAME bad.nan-trust RC 2 ARGS fit-trust --initial nan MATCH "--initial" "nan" "\\[0, 1\\]")
tava_cli_check(NAME bad.inf RC 2 ARGS solve --after-scan 0.3 ${THETA} --kappa inf MATCH "--kappa" "inf" "\\[0, [0-9e+]+\\]")
tava_cli_check(NAME bad.list RC 2 ARGS solve --after-scan 0.3 --theta 1,2,3
               MATCH "--theta" "1,2,3" "3 values" "expected 4")
tava_cli_check(NAME bad.list-empty-item RC 2 ARGS solve --after-scan 0.3 --theta 1,,3,4 MATCH "--theta" "''")
tava_cli_check(NAME bad.theta-range RC 2 ARGS solve --after-scan 0.3 --theta 60,-5,15,35
               MATCH "--theta" "beta0" "-5" "\\[1e-0?9, 1e\\+0?9\\]")
tava_cli_check(NAME bad.gamma RC 2 ARGS solve --after-scan 0.3 ${THETA} --gamma 2 MATCH "--gamma" "2" "\\[0, 1\\]")
tava_cli_check(NAME bad.sites-left RC 2 ARGS solve --after-scan 0.3 ${THETA} --sites-left 0
               MATCH "--sites-left" "0" "\\[1, [0-9]+\\]")
# tava serve refuses bad limits before it opens the database (the folder below does not exist)
tava_cli_check(NAME bad.serve-agent-key RC 2 ARGS serve --study exp2 --db /nonexistent-tava-dir/t.db --agent-key short
               MATCH "--agent-key" "5 characters" "16 to 200")
tava_cli_check(NAME bad.serve-enroll-rate RC 2 ARGS serve --study exp2 --db /nonexistent-tava-dir/t.db --enroll-rate -1
               MATCH "--enroll-rate" "-1" "\\[0, ")
tava_cli_check(NAME bad.serve-agent-max-agents RC 2 ARGS serve --study exp2 --db /nonexistent-tava-dir/t.db --agent-max-agents 0
               MATCH "--agent-max-agents" "\\[1, 1000000\\]")
# Several studies (issue 25): --study is repeatable, each study needs its own name; --help says so.
tava_cli_check(NAME bad.serve-same-study-twice RC 2 ARGS serve --study exp2 --study exp2 --db /nonexistent-tava-dir/t.db
               MATCH "--study" "'exp2' is a second study named 'exp2-uninformed'")
tava_cli_check(NAME serve.help-several-studies ARGS serve --help MATCH "repeatable: each study at /s/"
               "studies added on the admin page are served again")
tava_cli_check(NAME print-study.testbed-limits ARGS simulate --print-study exp2 MATCH "max_participants = 1000" "fast_answer_ms = 500"
               "timeout_min = 90" "completion_code = \"\"" "screened_out_code = \"\"")
# The expected duration from the study's definition (issue 23) and the warnings before a real study, on stderr:
# exp2's consent says about 50 minutes and its definition needs 40 to 60 (tests/study's duration_test: no warning
# of it, and one for a consent saying 30); no contact, no ethics approval.
tava_cli_check(NAME print-study.expected-duration ARGS simulate --print-study exp2
               MATCH "expected duration: about [45][0-9] min \\([0-9]+ before mission 1, [0-9]+ per mission"
                     "warning: \\[testbed\\] contact is empty" "warning: \\[testbed\\] ethics_approval is empty"
                     "warning: \\[testbed\\] completion_code is empty")
tava_cli_check(NAME bad.observe-trust RC 2 ARGS irl --observe 0,1,1.5,0.5 MATCH "--observe" "TRUST" "1\\.5" "\\[0, 1\\]")
tava_cli_check(NAME bad.observe-list RC 2 ARGS irl --observe 0,1,0.5 MATCH "--observe" "0,1,0\\.5" "expected 4")
tava_cli_check(NAME bad.observe-action RC 2 ARGS irl --observe 0,2,0.5,0.5 MATCH "--observe" "ACT" "2" "0 or 1")
tava_cli_check(NAME bad.behaviour RC 2 ARGS solve --after-scan 0.3 ${THETA} --behaviour foo
               MATCH "--behaviour" "foo" "brd")
tava_cli_check(NAME bad.demo-weight RC 2 ARGS demo --health-weight 1.2 MATCH "--health-weight" "1\\.2" "\\[0, 1\\]")
tava_cli_check(NAME bad.demo-sites RC 2 ARGS demo --sites 0 MATCH "--sites" "0" "\\[1, [0-9]+\\]")
tava_cli_check(NAME bad.missing-option RC 2 ARGS solve MATCH "--after-scan")
tava_cli_check(NAME bad.no-command RC 2 ARGS)

# Messages name the option (and, for --theta, the component) with its own accepted range.
tava_cli_check(NAME bad.step-names-option RC 2 ARGS irl --step 0.3 MATCH "--step" "0\\.3")
tava_cli_check(NAME bad.theta-nan-range RC 2 ARGS solve --after-scan 0.3 --theta 60,nan,15,35
               MATCH "--theta" "nan" "beta0")

# ---- a file or folder that cannot be written: exit code 74 (I/O), never 2, and the message names the path ------
# (a regular file used as the output folder's parent cannot be a folder, whoever runs the tests)
set(NOT_A_FOLDER ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
tava_cli_check(NAME io.report-out RC 74 ARGS report --data ${PROJECT_SOURCE_DIR}/tests/stats/data/report
                                             --out ${NOT_A_FOLDER}/report
               MATCH "CMakeLists\.txt/report/figures: cannot create the folder")
tava_cli_check(NAME io.power-out RC 74 ARGS power --participants 3 --replications 1 --out ${NOT_A_FOLDER}/power
               MATCH "CMakeLists\.txt/power: cannot create the folder")
tava_cli_check(NAME io.prior-out RC 74 ARGS prior show --out ${NOT_A_FOLDER}/prior.json
               MATCH "CMakeLists\.txt/prior\.json: cannot be written")

# ---- no command ever prints NaN, even at the edges of the accepted ranges -------------------------------
tava_cli_check(NAME edge.solve-extremes
               ARGS solve --after-scan 1 --prior-threat 1 --theta 1e9,1e-9,0,0 --kappa 1e6 --health-cost 1e6
                    --time-cost 0 --json MATCH "\"recommendation\":1")
tava_cli_check(NAME edge.solve-extremes-human
               ARGS solve --after-scan 0 --prior-threat 0 --theta 1e-9,1e-9,0,0 --kappa 0 --gamma 1 --sites-left 200
               MATCH "recommendation")
tava_cli_check(NAME edge.solve-huge-counts
               ARGS solve --after-scan 0.5 --theta 1,1,1e9,1e9 --successes 1000000 --failures 1000000 --json
               MATCH "\"trust\":0\\.5")
tava_cli_check(NAME edge.irl-extremes
               ARGS irl --kappa 1e6 --health-cost 1e6 --observe 0,1,0,0.5 --observe 1,0,0,0.5 --observe 1,1,1,1 --json
               MATCH "\"posterior_mean\":")
tava_cli_check(NAME edge.irl-human-extremes ARGS irl --kappa 1e6 --step 1 --observe 0,1,0,0 --observe 1,0,1,1
               MATCH "posterior mean")
tava_cli_check(NAME edge.fit-trust-zeros ARGS fit-trust --initial 0 --reports 0:0,0:0,0:0 --json MATCH "\"converged\":true")
tava_cli_check(NAME edge.fit-trust-ones ARGS fit-trust --initial 1 --reports 1:1,1:1,1:1,1:1 MATCH "converged")
tava_cli_check(NAME edge.demo-one-site ARGS demo --sites 1 --health-weight 1 --json MATCH "\"missions\":")

# One observation, one report, five sites (the same commands as above on other input).
tava_cli_check(NAME irl.one-observation ARGS irl --observe 1,1,0.5,0.5 --json MATCH "\"posterior_mean\":0\\.[0-9]+")
tava_cli_check(NAME fit-trust.one-report ARGS fit-trust --initial 0.6 --reports 1:0.7 --json MATCH "\"converged\":true")
tava_cli_check(NAME demo.five-sites ARGS demo --sites 5 MATCH "adaptive-learner")

# Maximum a posteriori with the population prior: recorded in the output, and a bad name is exit 2.
tava_cli_check(NAME fit-trust.map ARGS fit-trust --initial 0.7 --reports 1:0.72,1:0.76,0:0.6 --estimation map --json
               MATCH "\"estimation\":\"map\"" "\"converged\":true" "\"log_posterior\":")
tava_cli_check(NAME bad.estimation RC 2 ARGS fit-trust --initial 0.7 --estimation bayes MATCH "--estimation" "bayes" "mle")

# A prior file whose "format" is not a string (found by fuzz_prior: it used to end in std::terminate).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/prior-format-array.json "{\"format\":[[0,1],[0.5,0.5],[1,0]]}")
tava_cli_check(NAME bad.prior-format RC 2 ARGS irl --prior ${CMAKE_CURRENT_BINARY_DIR}/prior-format-array.json
               MATCH "prior-format-array.json" "\"format\" must be")

# tava calibrate: a bad target table is exit 2 naming the line and the column; the shipped Table 1 files load,
# fit (a tiny run) and validate.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bad-target.csv "measure,strategy,mean,sd,n\nagreements,non-learner,36,abc,30\n")
tava_cli_check(NAME bad.calibrate-target RC 2
               ARGS calibrate --target ${CMAKE_CURRENT_BINARY_DIR}/bad-target.csv --fit layout.scan_a --out ${CMAKE_CURRENT_BINARY_DIR}/calib-bad
               MATCH "bad-target.csv:2: sd: 'abc' is not a number > 0")
tava_cli_check(NAME calibrate.tiny-fit-and-validate
               ARGS calibrate --study exp1 --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv --fit layout.scan_a
                    --participants 3 --max-evaluations 2 --no-se --validate ${PROJECT_SOURCE_DIR}/data/table1_exp2.csv
                    --out ${CMAKE_CURRENT_BINARY_DIR}/calib-tiny --json
               MATCH "\"distance\":[0-9]" "\"name\":\"layout.scan_a\"" "\"fitted\":" "\"inside\":(true|false)")

# The model family's keys fit (docs/population.md §1.1), coarse to fine, with bootstrap SEs, profiles and the
# out-of-sample distance; bad values of the new options are exit 2 naming the option and the range.
tava_cli_check(NAME calibrate.family-bootstrap-profile
               ARGS calibrate --study exp1 --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv
                    --fit population.discount_slope,population.scan_noise_sd,population.choice_weight_shift --participants 4 --early-participants 2
                    --max-evaluations 4 --bootstrap 2 --bootstrap-evaluations 2 --profile 3
                    --validate ${PROJECT_SOURCE_DIR}/data/table1_exp2.csv --out ${CMAKE_CURRENT_BINARY_DIR}/calib-family --json
               MATCH "\"se_method\":\"parametric bootstrap \\(2 refits" "\"name\":\"population.discount_slope\""
                     "\"fitted_distance\":[0-9]" "\"profiles\":\\[\\{\"distances\":\\[[0-9.e+-]+,[0-9.e+-]+,[0-9.e+-]+\\]")
tava_cli_check(NAME bad.calibrate-profile RC 2
               ARGS calibrate --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv --fit layout.scan_a --profile 2
                    --out ${CMAKE_CURRENT_BINARY_DIR}/calib-bad-profile
               MATCH "--profile: 2 must be 0 \\(off\\) or in \\[3, 101\\]")
tava_cli_check(NAME bad.calibrate-early RC 2
               ARGS calibrate --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv --fit layout.scan_a --participants 10
                    --early-participants 20 --out ${CMAKE_CURRENT_BINARY_DIR}/calib-bad-early
               MATCH "--early-participants: 20 must be 0 \\(off\\) or in \\[2, --participants = 10\\]")
tava_cli_check(NAME bad.calibrate-starts RC 2
               ARGS calibrate --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv --fit layout.scan_a --starts 0
                    --out ${CMAKE_CURRENT_BINARY_DIR}/calib-bad-starts
               MATCH "--starts: 0 is outside \\[1, 100\\]")
tava_cli_check(NAME calibrate.multi-start
               ARGS calibrate --study exp1 --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv --fit layout.scan_a
                    --participants 3 --max-evaluations 4 --starts 2 --no-se --out ${CMAKE_CURRENT_BINARY_DIR}/calib-starts --json
               MATCH "\"starts\":\\[\\{\"distance\":[0-9.e+-]+,\"values\":\\[[0-9.e+-]+\\]\\},\\{")
tava_cli_check(NAME bad.calibrate-model RC 2
               ARGS calibrate --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv --fit layout.scan_a --model charisma
                    --out ${CMAKE_CURRENT_BINARY_DIR}/calib-bad-model
               MATCH "--model: 'charisma' is not one of disuse, own-judgement")
tava_cli_check(NAME bad.calibrate-unknown-parameter RC 2
               ARGS calibrate --target ${PROJECT_SOURCE_DIR}/data/table1_exp1.csv --fit charisma
                    --out ${CMAKE_CURRENT_BINARY_DIR}/calib-bad-name
               MATCH "--fit: 'charisma' is not a calibratable parameter \\(.*population\\.discount_slope.*population\\.scan_noise_sd")

# ---- tasks beyond the paper (docs/scenarios.md): the example studies, and bad task tables (exit 2 naming the key)
set(EXAMPLES ${PROJECT_SOURCE_DIR}/examples/studies)
foreach(example drone battery balanced drone-battery)
  tava_cli_check(NAME task.simulate-${example}
                 ARGS simulate --study ${EXAMPLES}/${example}.toml --participants 6 --seed 1 --threads 2
                      --out ${CMAKE_CURRENT_BINARY_DIR}/task-${example}
                 MATCH "adaptive-learner" "wrote .*missions.csv")
endforeach()
set_tests_properties(cli.task.simulate-drone-battery PROPERTIES FIXTURES_SETUP task_drone_battery)
# `tava prior learn` over the 3-simplex of a 3-action study's trials: a prior file of the study's objectives.
tava_cli_check(NAME task.prior-learn
               ARGS prior learn --study ${EXAMPLES}/drone-battery.toml
                    --trials ${CMAKE_CURRENT_BINARY_DIR}/task-drone-battery/trials.csv
                    --out ${CMAKE_CURRENT_BINARY_DIR}/task-drone-battery-prior.json
               MATCH "learned a prior from 6 participants \\(720 trials\\)" "mean weights health 0\\.[0-9]+, time 0\\.[0-9]+, battery 0\\.[0-9]+")
set_tests_properties(cli.task.prior-learn PROPERTIES FIXTURES_REQUIRED task_drone_battery)
tava_cli_check(NAME task.prior-show ARGS prior show uniform --step 0.5 --study ${EXAMPLES}/drone-battery.toml
               MATCH "\"battery\"" "0\\.1666666")
# The paper's trials.csv read with the 3-action study: action 2 of exp2 is fine, an action beyond the task is not.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/task-bad-action/missions.csv
     "study,participant,source,mission,strategy,prior,layout_seed,sites,preference_health,initial_trust\ns,p,human,1,non-learner,uniform,1,1,0.5,0.5\n")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/task-bad-action/trials.csv
     "study,participant,mission,site,after_scan,recommendation,action,trust_report\ns,p,1,1,0.5,0,3,0.5\n")
tava_cli_check(NAME task.prior-learn-bad-action RC 2
               ARGS prior learn --study ${EXAMPLES}/drone-battery.toml
                    --trials ${CMAKE_CURRENT_BINARY_DIR}/task-bad-action/trials.csv
               MATCH "trials.csv.*3 is not an action of the study \\(0\\.\\.2\\)")

set(TASK_ACTIONS "[[action]]\nid = \"alone\"\n[[action]]\nid = \"robot\"\n")
set(TASK_HEALTH "[[objective]]\nid = \"health\"\nmodel_cost = [[0, 0], [10, 0]]\nworld_cost = [[0, 0], [5, 0]]\n")
set(TASK_TIME "[[objective]]\nid = \"time\"\nmodel_cost = [[0, 10], [0, 10]]\nworld_cost = [[20, 35], [20, 35]]\n")
set(TASK_WEIGHTS "[population]\nweights = { distribution = \"dirichlet\", mean = [0.5, 0.5] }\n")
function(bad_task name text)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/task-bad-${name}.toml "${text}")
  tava_cli_check(NAME task.bad-${name} RC 2 ARGS simulate --study ${CMAKE_CURRENT_BINARY_DIR}/task-bad-${name}.toml
                 --participants 1 --out ${CMAKE_CURRENT_BINARY_DIR}/task-bad-out MATCH ${ARGN})
endfunction()
bad_task(shape "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"time\"\nmodel_cost = [[0, 10, 3], [0, 10]]\nworld_cost = [[20, 35], [20, 35]]\n"
         "objective\\.time\\.model_cost: row 1 has 3 costs, needs one per action \\(2\\)")
bad_task(rows "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"time\"\nmodel_cost = [[0, 10]]\nworld_cost = [[20, 35], [20, 35]]\n"
         "objective\\.time\\.model_cost: needs 2 rows \\(no threat, threat\\), has 1")
bad_task(nan "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"time\"\nmodel_cost = [[0, nan], [0, 10]]\nworld_cost = [[20, 35], [20, 35]]\n"
         "objective\\.time\\.model_cost: nan is not a cost in \\[0, 1e9\\]")
bad_task(infinite "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"time\"\nmodel_cost = [[0, 10], [0, 10]]\nworld_cost = [[20, inf], [20, 35]]\n"
         "objective\\.time\\.world_cost: inf is not a cost in \\[0, 1e9\\]")
bad_task(dominating "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"time\"\nmodel_cost = [[0, 0], [0, 0]]\nworld_cost = [[20, 35], [20, 35]]\n"
         "the action 'robot' costs no more than every other action on every objective and outcome")
bad_task(one-action "${TASK_WEIGHTS}[[action]]\nid = \"alone\"\n[[objective]]\nid = \"health\"\nmodel_cost = [[0], [10]]\nworld_cost = [[0], [5]]\n[[objective]]\nid = \"time\"\nmodel_cost = [[1], [1]]\nworld_cost = [[1], [1]]\n"
         "action: needs at least 2 \\[\\[action\\]\\] tables, has 1")
bad_task(no-actions "${TASK_WEIGHTS}${TASK_HEALTH}${TASK_TIME}" "action: a study with \\[\\[objective\\]\\] tables needs \\[\\[action\\]\\] tables too")
bad_task(id "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"Time\"\nmodel_cost = [[0, 10], [0, 10]]\nworld_cost = [[20, 35], [20, 35]]\n"
         "objective\\[2\\]\\.id: 'Time' must be 1 to 40 of a-z, 0-9, _ starting with a letter")
bad_task(twice "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}${TASK_HEALTH}" "objective\\[2\\]\\.id: 'health' appears twice")
bad_task(column "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"site\"\nmodel_cost = [[0, 10], [0, 10]]\nworld_cost = [[20, 35], [20, 35]]\n"
         "an objective's column 'site' is also another column of the data files")
bad_task(no-weights "${TASK_ACTIONS}${TASK_HEALTH}${TASK_TIME}" "population\\.weights: a study with \\[\\[objective\\]\\] tables needs the population's weights")
bad_task(weights-size "[population]\nweights = { distribution = \"dirichlet\", mean = [0.5, 0.3, 0.2] }\n${TASK_ACTIONS}${TASK_HEALTH}${TASK_TIME}"
         "population\\.weights\\.mean: has 3 entries, needs one per objective \\(2\\)")
bad_task(paper-key "[model]\nhealth_cost = 5.0\n${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}${TASK_TIME}"
         "model\\.health_cost: belongs to the paper's task")
bad_task(unknown-key "${TASK_WEIGHTS}${TASK_ACTIONS}${TASK_HEALTH}[[objective]]\nid = \"time\"\ncolour = \"red\"\nmodel_cost = [[0, 10], [0, 10]]\nworld_cost = [[20, 35], [20, 35]]\n"
         "unknown key 'objective\\[2\\]\\.colour'")
bad_task(grid "[model]\ngrid_step = 0.01\n[population]\nweights = { distribution = \"dirichlet\", mean = [0.25, 0.25, 0.25, 0.25] }\n${TASK_ACTIONS}${TASK_HEALTH}${TASK_TIME}[[objective]]\nid = \"wear\"\nmodel_cost = [[0, 1], [0, 1]]\nworld_cost = [[0, 1], [0, 1]]\n[[objective]]\nid = \"fuel\"\nmodel_cost = [[1, 0], [1, 0]]\nworld_cost = [[1, 0], [1, 0]]\n"
         "model\\.grid_step: 0\\.01 gives 176851 weight points for 4 objectives \\(at most 20000\\); use a coarser step, e\\.g\\. 0\\.025")
bad_task(informed "base = \"exp1\"\n[population]\nweights = { distribution = \"dirichlet\", mean = [0.4, 0.3, 0.3] }\n${TASK_ACTIONS}${TASK_HEALTH}${TASK_TIME}[[objective]]\nid = \"wear\"\nmodel_cost = [[0, 1], [0, 1]]\nworld_cost = [[0, 1], [0, 1]]\n"
         "prior 'informed': defined for two objectives; give a prior file for 3")
# The model family's weight shifts need the paper's two objectives (docs/population.md §1.1).
bad_task(weight-shift "[population]\nchoice_weight_shift = -0.1\nweights = { distribution = \"dirichlet\", mean = [0.4, 0.3, 0.3] }\n${TASK_ACTIONS}${TASK_HEALTH}${TASK_TIME}[[objective]]\nid = \"wear\"\nmodel_cost = [[0, 1], [0, 1]]\nworld_cost = [[0, 1], [0, 1]]\n"
         "population\\.choice_weight_shift: -0\\.1 shifts a health weight, which only a task of two objectives has \\(this one has 3\\)")
tava_cli_check(NAME task.calibrate-health-weight RC 2
               ARGS calibrate --study ${EXAMPLES}/drone.toml --target ${PROJECT_SOURCE_DIR}/data/table1_exp2.csv
                    --fit population.health_weight --out ${CMAKE_CURRENT_BINARY_DIR}/task-calibrate
               MATCH "--fit: 'population\\.health_weight' is a key of the paper's task")
# `tava solve` and `tava irl` on a study's task: weights over its objectives, actions 0..n-1.
tava_cli_check(NAME task.solve ARGS solve --study ${EXAMPLES}/drone-battery.toml --after-scan 0.6 --theta 60,30,15,35
                    --robot-weights 0.6,0.2,0.2 --json
               MATCH "\"action\":\"drone\"" "\"q\":\\[-?[0-9.]+,-?[0-9.]+,-?[0-9.]+\\]" "\"robot_weights\":\\[0\\.6,0\\.2,0\\.2\\]")
tava_cli_check(NAME task.solve-needs-weights RC 2 ARGS solve --study ${EXAMPLES}/drone-battery.toml --after-scan 0.6
                    --theta 60,30,15,35
               MATCH "--robot-weights: required for the 3 objectives of --study")
tava_cli_check(NAME task.solve-bad-weights RC 2 ARGS solve --study ${EXAMPLES}/drone-battery.toml --after-scan 0.6
                    --theta 60,30,15,35 --robot-weights 0.6,0.6,0.2
               MATCH "robot_weights: weights sum to 1\\.4, must sum to 1")
tava_cli_check(NAME task.solve-costs-of-the-study RC 2 ARGS solve --study ${EXAMPLES}/drone-battery.toml --after-scan 0.6
                    --theta 60,30,15,35 --robot-weights 0.6,0.2,0.2 --health-cost 3
               MATCH "--health-cost: the costs are the task's of --study")
tava_cli_check(NAME task.irl ARGS irl --study ${EXAMPLES}/drone-battery.toml --step 0.5 --observe 0,2,0.4,0.8 --json
               STDOUT_NOT "\"posterior_mean\":"
               MATCH "\"objectives\":\\[\"health\",\"time\",\"battery\"\\]" "\"grid_weights\":\\[\\[0\\.0,0\\.0,1\\.0\\]")
tava_cli_check(NAME task.irl-bad-action RC 2 ARGS irl --study ${EXAMPLES}/drone-battery.toml --observe 0,3,0.4,0.8
               MATCH "--observe #1 ACT: 3 is not an action \\(0\\.\\.2\\)")

# ---- tava restore: bad input named (the restore itself: tests/deploy/restore_test.sh) ------------------------
tava_cli_check(NAME restore.missing-backup ARGS restore --from no-such-backup.db --db restored.db RC 2
               MATCH "--from: 'no-such-backup.db' does not exist or is not a file")
tava_cli_check(NAME restore.missing-folder ARGS restore --from ${PROJECT_SOURCE_DIR}/README.md --db /no/such/folder/tava.db RC 2
               MATCH "--db: the folder '/no/such/folder' does not exist")

# ---- tava accounts: the admin accounts of a database, in order on one fresh file (the server side:
# tests/server/accounts_test.cpp). A one-time password is 5 groups of 5 letters/digits (NONFINITE_OK: one may
# read "nan" or "inf"). ---------------------------------------------------------------------------------------
set(ACCOUNTS_DB ${CMAKE_CURRENT_BINARY_DIR}/accounts-cli.db)
set(OTP "[a-z2-9][a-z2-9][a-z2-9][a-z2-9][a-z2-9]")
set(OTP "${OTP}-${OTP}-${OTP}-${OTP}-${OTP}")
add_test(NAME cli.accounts.fresh COMMAND ${CMAKE_COMMAND} -E rm -f ${ACCOUNTS_DB} ${ACCOUNTS_DB}-wal ${ACCOUNTS_DB}-shm)
set_tests_properties(cli.accounts.fresh PROPERTIES FIXTURES_SETUP accounts_db LABELS cli)
tava_cli_check(NAME accounts.add NONFINITE_OK ARGS accounts add --db ${ACCOUNTS_DB} --name olga --role owner
               MATCH "added owner 'olga'" "one-time password \\(shown once, not stored; the first login must set a new one\\)"
                     "\n  ${OTP}\n")
tava_cli_check(NAME accounts.add-json NONFINITE_OK ARGS accounts add --db ${ACCOUNTS_DB} --name vic --role viewer --json
               MATCH "\"name\":\"vic\"" "\"role\":\"viewer\"" "\"password\":\"${OTP}\"")
tava_cli_check(NAME accounts.add-taken RC 2 ARGS accounts add --db ${ACCOUNTS_DB} --name olga --role viewer
               MATCH "name: an account 'olga' exists already")
tava_cli_check(NAME accounts.add-bad-role RC 2 ARGS accounts add --db ${ACCOUNTS_DB} --name rex --role admin
               MATCH "--role: 'admin' is not a role \\(owner, researcher or viewer\\)")
tava_cli_check(NAME accounts.add-bad-name RC 2 ARGS accounts add --db ${ACCOUNTS_DB} --name "a b" --role viewer
               MATCH "name: 'a b' is not an account name \\(1 to 64 letters, digits")
tava_cli_check(NAME accounts.list ARGS accounts list --db ${ACCOUNTS_DB}
               MATCH "olga +owner +one-time password not yet changed" "vic +viewer" STDOUT_NOT "argon2")
tava_cli_check(NAME accounts.list-json ARGS accounts list --db ${ACCOUNTS_DB} --json
               MATCH "\"name\":\"olga\"" "\"must_change_password\":true" "\"created_at\":\"[0-9T:.-]+Z\""
               STDOUT_NOT "argon2" "password_hash")
tava_cli_check(NAME accounts.reset NONFINITE_OK ARGS accounts reset --db ${ACCOUNTS_DB} --name olga
               MATCH "reset 'olga'" "\n  ${OTP}\n")
tava_cli_check(NAME accounts.reset-unknown RC 2 ARGS accounts reset --db ${ACCOUNTS_DB} --name nobody
               MATCH "account 'nobody': no such account")
tava_cli_check(NAME accounts.remove ARGS accounts remove --db ${ACCOUNTS_DB} --name vic MATCH "removed 'vic'")
tava_cli_check(NAME accounts.remove-unknown RC 2 ARGS accounts remove --db ${ACCOUNTS_DB} --name vic
               MATCH "account 'vic': no such account")
tava_cli_check(NAME accounts.list-after ARGS accounts list --db ${ACCOUNTS_DB} --json
               MATCH "\"name\":\"olga\"" STDOUT_NOT "\"vic\"")
set(accounts_order cli.accounts.fresh)
foreach(t add add-json add-taken add-bad-role add-bad-name list list-json reset reset-unknown remove remove-unknown
        list-after)
  set_tests_properties(cli.accounts.${t} PROPERTIES FIXTURES_REQUIRED accounts_db DEPENDS "${accounts_order}")
  set(accounts_order cli.accounts.${t})
endforeach()
tava_cli_check(NAME accounts.help ARGS accounts --help MATCH "add" "list" "remove" "reset")
tava_cli_check(NAME accounts.add-help ARGS accounts add --help
               MATCH "--db" "--name" "--role" "owner \\(everything" "researcher \\(also excludes" "viewer \\(reads")
tava_cli_check(NAME accounts.none RC 2 ARGS accounts MATCH "A subcommand is required|subcommand")

# ---- an unknown command: exit 2 naming it, with or without --help (CLI11 alone printed the top-level help) ----
tava_cli_check(NAME unknown-command ARGS frobnicate RC 2 MATCH "unknown command 'frobnicate'" "commands: .*simulate")
tava_cli_check(NAME unknown-command.help ARGS frobnicate --help RC 2 MATCH "unknown command 'frobnicate'"
               STDOUT_NOT "Subcommands")
tava_cli_check(NAME unknown-command.after-flag ARGS --version-typo simulat RC 2 MATCH "unknown command 'simulat'")
tava_cli_check(NAME known-command.help ARGS restore --help MATCH "--from" "--db" "--json")

# scripts/calibrate-paper.sh (the README's calibration) at SIZE=smoke: every step and file, and the README's
# calibrate command names the parameters the script fits
add_test(NAME cli.calibrate-paper-script COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/calibrate_paper_test.sh $<TARGET_FILE:tava>
                                                 ${PROJECT_SOURCE_DIR})

# ---- tava sweep: one run, threads, shares merged, a cell limit and a signal resumed: the same bytes ----------
add_test(NAME cli.sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sweep_test.sh $<TARGET_FILE:tava>)
set_tests_properties(cli.sweep PROPERTIES TIMEOUT 60 LABELS cli)
tava_cli_check(NAME bad.sweep-key RC 2 ARGS sweep --vary population.kapa=1 --out /nonexistent-tava-dir/s
               MATCH "--vary: 'population\\.kapa' is not a numeric key of the study file \\(.*population\\.kappa")
tava_cli_check(NAME bad.sweep-range RC 2 ARGS sweep --vary model.gamma=0.5,1.5 --out /nonexistent-tava-dir/s
               MATCH "--vary model\\.gamma: 1\\.5 is outside \\[0, 1\\]")
tava_cli_check(NAME bad.sweep-steps RC 2 ARGS sweep --vary model.gamma=0.1:0.9:1 --out /nonexistent-tava-dir/s
               MATCH "--vary model\\.gamma: N '1' is not an integer in \\[2, 1000\\]")
tava_cli_check(NAME bad.sweep-task RC 2 ARGS sweep --task 3/2 --out /nonexistent-tava-dir/s MATCH "--task I: 3 is outside \\[1, 2\\]")
tava_cli_check(NAME bad.sweep-participants RC 2 ARGS sweep --participants 1 --out /nonexistent-tava-dir/s
               MATCH "--participants" "\\[2, 100000\\]")
# tava sweep --slurm through a single-node Slurm the test starts and stops (skipped where it cannot start).
add_test(NAME slurm.sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:tava>)
set_tests_properties(slurm.sweep PROPERTIES TIMEOUT 60 LABELS slurm SKIP_RETURN_CODE 77)
add_test(NAME cli.power.golden COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/power_golden_test.sh $<TARGET_FILE:tava>)
set_tests_properties(cli.power.golden PROPERTIES TIMEOUT 60 LABELS cli)
