"""(a) A closed-loop robot agent driven site by site by another Python simulator.

The "world" below is a stand-in for a researcher's own simulator (a drone scan, a threat, a person with Beta
trust who follows or not): it knows nothing about tava except the agent's three calls. The agent is a
tava.Session; the person's truth stays in the world, as in a real study.

    PYTHONPATH=build/python python3 examples/python/closed_loop_agent.py [--strategy adaptive-learner] [--seed 7]
"""
import argparse
import random

import tava


class World:
    """A toy search-and-threat mission: 40 sites, threat with probability 0.575, a noisy drone scan, and a
    person who values health at 0.8, follows with probability equal to their trust, and reports trust."""

    def __init__(self, seed, sites=40, health_weight=0.8):
        self.rng = random.Random(seed)
        self.sites = sites
        self.health_weight = health_weight
        self.alpha, self.beta = 7.0, 3.0  # the person's trust, Beta(alpha, beta)

    def trust(self):
        return self.alpha / (self.alpha + self.beta)

    def scan(self):
        self.threat = int(self.rng.random() < 0.575)
        noise = self.rng.betavariate(4, 28)
        return 1 - noise if self.threat else noise

    def choose(self, recommendation, after_scan):
        if self.rng.random() < self.trust():
            return recommendation
        # Otherwise the person's own myopic choice: the robot (1) iff w_h·10·s > (1 − w_h)·10.
        return int(self.health_weight * after_scan > 1 - self.health_weight)

    def outcome(self, action):
        # The person judges the recommendation after seeing the threat, and updates their trust.
        good = (self.threat == 1) == (action == 1) or self.health_weight < 0.5
        if good:
            self.alpha += 2
        else:
            self.beta += 3
        report = round(self.trust() * 50) / 50  # a slider in steps of 2 out of 100
        return self.threat, report


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strategy", default="adaptive-learner")
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()

    world = World(args.seed)
    agent = tava.Session("exp2", args.strategy, initial_trust=world.trust(), sites=world.sites)
    while not agent.finished:
        after_scan = world.scan()
        prompt = agent.prompt(after_scan)                   # the robot recommends
        action = world.choose(prompt.recommendation, after_scan)
        threat, report = world.outcome(action)
        record = agent.submit(action, threat, report)       # the robot learns
        print(f"site {record.site + 1:2d}  scan {after_scan:.2f}  recommend {prompt.recommendation}  "
              f"chose {action}  threat {threat}  trust {report:.2f} (robot's estimate "
              f"{record.trust_estimate:.2f})  health weight estimate {record.weight_estimate[0]:.2f}")
    summary = agent.summary(preference_health=world.health_weight)
    print(f"{args.strategy}: agreements {summary['agreements']}/{world.sites}, average trust "
          f"{summary['average_trust']:.2f}, performance {summary['performance']:.1f}")


if __name__ == "__main__":
    main()
