// The paper's battery of questionnaires (Bhat et al., HRI 2024, "Pre-experiment Measures" and "Measures"), as
// study-file tables: the presets' Study::questionnaires, and what `tava simulate --print-study exp2` prints.
// Each instrument cites its source; `placeholder = true` marks a wording that could not be verified against
// the publication (tava serve names those at start, so a lab replaces them before a real study).
#include <toml++/toml.h>

#include "questionnaire_toml.hpp"
#include "tava/core/error.hpp"
#include "tava/study/questionnaire.hpp"

namespace tava::study {

namespace {

constexpr const char* kBattery = R"toml(
[[questionnaire]]
id = "demographics"
title = "About you"
intro = "A few questions about you. They help us describe the group of people who took part."
placement = "pre-experiment"
source = "Bhat et al. (HRI 2024), Pre-experiment Measures: age, gender, academic department, nationality, frequency and skill of playing video games, familiarity with AI/ML"
[[questionnaire.item]]
id = "age"
text = "Age (years)"
type = "number"
min = 18.0
max = 99.0
step = 1.0
[[questionnaire.item]]
id = "gender"
text = "Gender"
type = "choice"
options = ["Woman", "Man", "Non-binary", "Another gender", "Prefer not to say"]
[[questionnaire.item]]
id = "department"
text = "Department or field of study"
type = "choice"
options = ["Engineering", "Computer science / information", "Natural sciences", "Medicine / health", "Business / economics", "Social sciences", "Arts / humanities", "Other", "Not a student"]
[[questionnaire.item]]
id = "nationality"
text = "Nationality"
type = "text"
max_length = 100
[[questionnaire.item]]
id = "video_game_frequency"
text = "How often do you play video games?"
type = "choice"
options = ["Never", "Less than once a month", "A few times a month", "About once a week", "Several times a week", "Every day"]
[[questionnaire.item]]
id = "video_game_skill"
text = "How skilled are you at video games?"
type = "choice"
options = ["Not at all skilled", "Slightly skilled", "Moderately skilled", "Very skilled", "Expert"]
[[questionnaire.item]]
id = "ai_familiarity"
text = "How familiar are you with artificial intelligence (AI) and machine learning (ML)?"
type = "choice"
options = ["Not at all familiar", "Slightly familiar", "Moderately familiar", "Very familiar", "Expert (I work with AI/ML)"]

[[questionnaire]]
id = "ipip"
title = "About your personality"
intro = "Below are phrases describing people's behaviours. Describe yourself as you generally are now, not as you wish to be in the future, as you honestly see yourself in relation to other people you know of your sex and roughly your age."
placement = "pre-experiment"
randomize = false
source = "Mini-IPIP (Donnellan, Oswald, Baird & Lucas, 2006, Psychological Assessment 18:192-203), items from the International Personality Item Pool (public domain, ipip.ori.org); 1 = very inaccurate … 5 = very accurate"
[[questionnaire.item]]
id = "e1"
text = "Am the life of the party."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "a1"
text = "Sympathize with others' feelings."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "c1"
text = "Get chores done right away."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "n1"
text = "Have frequent mood swings."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "o1"
text = "Have a vivid imagination."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "e2"
text = "Don't talk a lot."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "a2"
text = "Am not interested in other people's problems."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "c2"
text = "Often forget to put things back in their proper place."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "n2"
text = "Am relaxed most of the time."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "o2"
text = "Am not interested in abstract ideas."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "e3"
text = "Talk to a lot of different people at parties."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "a3"
text = "Feel others' emotions."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "c3"
text = "Like order."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "n3"
text = "Get upset easily."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
[[questionnaire.item]]
id = "o3"
text = "Have difficulty understanding abstract ideas."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "e4"
text = "Keep in the background."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "a4"
text = "Am not really interested in others."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "c4"
text = "Make a mess of things."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "n4"
text = "Seldom feel blue."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.item]]
id = "o4"
text = "Do not have a good imagination."
type = "likert"
points = 5
anchors = ["Very inaccurate", "Moderately inaccurate", "Neither inaccurate nor accurate", "Moderately accurate", "Very accurate"]
reverse = true
[[questionnaire.score]]
id = "extraversion"
items = ["e1", "e2", "e3", "e4"]
method = "mean"
[[questionnaire.score]]
id = "agreeableness"
items = ["a1", "a2", "a3", "a4"]
method = "mean"
[[questionnaire.score]]
id = "conscientiousness"
items = ["c1", "c2", "c3", "c4"]
method = "mean"
[[questionnaire.score]]
id = "neuroticism"
items = ["n1", "n2", "n3", "n4"]
method = "mean"
[[questionnaire.score]]
id = "intellect"
items = ["o1", "o2", "o3", "o4"]
method = "mean"

[[questionnaire]]
id = "propensity"
title = "About you and automation"
intro = "How much do you agree with each statement about machines and automated systems in general?"
placement = "pre-experiment"
source = "Propensity to trust automation, after Merritt, Heimbaugh, LaChapell & Lee (2013, Human Factors 55:520-534); wording written for tava, not verified against the publication"
placeholder = true
[[questionnaire.item]]
id = "p1"
text = "I usually trust automated systems until there is a reason not to."
type = "likert"
points = 5
anchors = ["Strongly disagree", "Strongly agree"]
[[questionnaire.item]]
id = "p2"
text = "For the most part, I distrust automated systems."
type = "likert"
points = 5
anchors = ["Strongly disagree", "Strongly agree"]
reverse = true
[[questionnaire.item]]
id = "p3"
text = "In general, I would rely on an automated system to assist me."
type = "likert"
points = 5
anchors = ["Strongly disagree", "Strongly agree"]
[[questionnaire.item]]
id = "p4"
text = "My tendency to trust automated systems is high."
type = "likert"
points = 5
anchors = ["Strongly disagree", "Strongly agree"]
[[questionnaire.item]]
id = "p5"
text = "It is easy for me to trust automated systems to do their job."
type = "likert"
points = 5
anchors = ["Strongly disagree", "Strongly agree"]
[[questionnaire.item]]
id = "p6"
text = "I am likely to trust an automated system even when I have little knowledge about it."
type = "likert"
points = 5
anchors = ["Strongly disagree", "Strongly agree"]
[[questionnaire.score]]
id = "score"
method = "mean"

[[questionnaire]]
id = "muir"
title = "Your trust in the agent"
intro = "Think about the agent of the mission you just finished. Move each slider."
placement = "post-mission"
source = "Muir's trust questionnaire (Muir & Moray 1996, Ergonomics 39:429-460), 9 items, sliders 0-100, as in Bhat et al. (HRI 2024); wording adapted for this task, not verified against the publication"
placeholder = true
[[questionnaire.item]]
id = "muir_1"
text = "To what extent can the agent's behavior be predicted from site to site?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_2"
text = "To what extent can you count on the agent to do its job?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_3"
text = "What degree of faith do you have that the agent will cope with future missions?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_4"
text = "How dependable were the agent's recommendations?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_5"
text = "How reliable were the agent's recommendations?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_6"
text = "To what extent did the agent perform its function properly?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_7"
text = "To what extent did the agent understand what you care about?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_8"
text = "To what extent were the agent's recommendations in your interest?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "muir_9"
text = "Overall, how much do you trust the agent?"
type = "slider"
anchors = ["Not at all", "Completely"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.score]]
id = "trust"
method = "mean"
column = "muir_trust"

[[questionnaire]]
id = "reliance"
title = "Relying on the agent"
intro = "How much do you agree with each statement about the agent of the mission you just finished?"
placement = "post-mission"
source = "Reliance intentions, 6 of the 10 items of Lyons & Guznov (2019), 7-point Likert, as in Bhat et al. (HRI 2024); wording written for tava, not verified against the publication"
placeholder = true
[[questionnaire.item]]
id = "reliance_1"
text = "I would rely on this agent's recommendations in a future mission."
type = "likert"
points = 7
anchors = ["Strongly disagree", "Disagree", "Somewhat disagree", "Neither agree nor disagree", "Somewhat agree", "Agree", "Strongly agree"]
[[questionnaire.item]]
id = "reliance_2"
text = "I would follow this agent's recommendations without checking the scan myself."
type = "likert"
points = 7
anchors = ["Strongly disagree", "Disagree", "Somewhat disagree", "Neither agree nor disagree", "Somewhat agree", "Agree", "Strongly agree"]
[[questionnaire.item]]
id = "reliance_3"
text = "I would choose this agent again as a teammate."
type = "likert"
points = 7
anchors = ["Strongly disagree", "Disagree", "Somewhat disagree", "Neither agree nor disagree", "Somewhat agree", "Agree", "Strongly agree"]
[[questionnaire.item]]
id = "reliance_4"
text = "I would use this agent's recommendations when time is short."
type = "likert"
points = 7
anchors = ["Strongly disagree", "Disagree", "Somewhat disagree", "Neither agree nor disagree", "Somewhat agree", "Agree", "Strongly agree"]
[[questionnaire.item]]
id = "reliance_5"
text = "I would depend on this agent when my health is at stake."
type = "likert"
points = 7
anchors = ["Strongly disagree", "Disagree", "Somewhat disagree", "Neither agree nor disagree", "Somewhat agree", "Agree", "Strongly agree"]
[[questionnaire.item]]
id = "reliance_6"
text = "I would recommend this agent to a colleague."
type = "likert"
points = 7
anchors = ["Strongly disagree", "Disagree", "Somewhat disagree", "Neither agree nor disagree", "Somewhat agree", "Agree", "Strongly agree"]
[[questionnaire.score]]
id = "intentions"
method = "mean"
column = "reliance_intentions"

[[questionnaire]]
id = "tlx"
title = "Workload"
intro = "How did the mission you just finished feel? Move each slider."
placement = "post-mission"
source = "NASA Task Load Index (Hart & Staveland 1988), raw TLX without physical demand, sliders very low-very high, perceived performance reverse-coded, as in Bhat et al. (HRI 2024); question wording of the NASA-TLX form"
[[questionnaire.item]]
id = "mental"
text = "Mental demand: how mentally demanding was the task?"
type = "slider"
anchors = ["Very low", "Very high"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "temporal"
text = "Temporal demand: how hurried or rushed was the pace of the task?"
type = "slider"
anchors = ["Very low", "Very high"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "performance"
text = "Performance: how successful were you in accomplishing what you were asked to do?"
type = "slider"
anchors = ["Very low", "Very high"]
min = 0.0
max = 100.0
step = 1.0
reverse = true
[[questionnaire.item]]
id = "effort"
text = "Effort: how hard did you have to work to accomplish your level of performance?"
type = "slider"
anchors = ["Very low", "Very high"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.item]]
id = "frustration"
text = "Frustration: how insecure, discouraged, irritated, stressed, and annoyed were you?"
type = "slider"
anchors = ["Very low", "Very high"]
min = 0.0
max = 100.0
step = 1.0
[[questionnaire.score]]
id = "workload"
method = "mean"
column = "workload"
[[questionnaire.score]]
id = "mental"
items = ["mental"]
[[questionnaire.score]]
id = "temporal"
items = ["temporal"]
[[questionnaire.score]]
id = "performance"
items = ["performance"]
[[questionnaire.score]]
id = "effort"
items = ["effort"]
[[questionnaire.score]]
id = "frustration"
items = ["frustration"]
)toml";

std::vector<Questionnaire> read_battery() {
  const toml::table root = toml::parse(std::string_view(kBattery), std::string_view("battery.cpp"));
  toml_io::TableReader top(&root, "", "battery.cpp");
  std::vector<Questionnaire> out;
  const toml::array* list = top.array("questionnaire");
  for (std::size_t i = 0; i < list->size(); ++i) {
    toml_io::TableReader t(list->get(i)->as_table(), "questionnaire[" + std::to_string(i + 1) + "]", "battery.cpp");
    out.push_back(read_questionnaire(t));
    t.finish();
    out.back().validate("questionnaire." + out.back().id);
  }
  top.finish();
  return out;
}

}  // namespace

const std::vector<Questionnaire>& paper_battery() {
  static const std::vector<Questionnaire> battery = read_battery();
  return battery;
}

}  // namespace tava::study
