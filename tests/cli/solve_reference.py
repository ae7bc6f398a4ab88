#!/usr/bin/env python3
"""Q-values of `tava solve` computed from model.md alone (sections 2, 4, 5), for tests/cli's solve.* checks:
the trust-aware MDP over K sites by backward induction, two actions (0 alone, 1 armored robot)."""
import math
import sys


def q_values(K, s, theta, behaviour, w_robot, w_model, kappa=0.2, gamma=0.9, H=10.0, C=10.0, d_prior=0.575,
             successes=0, failures=0):
    a0, b0, vs, vf = theta
    alpha, beta = a0 + vs * successes, b0 + vf * failures

    def reward(w_h, d):  # expected immediate reward of each action at threat level d (section 2)
        return [-w_h * d * H, -(1.0 - w_h) * C]

    def human(t, d, rec):  # P(human action | recommendation) (section 4)
        if t > 1.0 or t < 0.0:
            raise ValueError
        rm = reward(w_model, d)
        if behaviour == "brd":
            z = [math.exp(kappa * r) for r in rm]
            q = [x / sum(z) for x in z]
        elif behaviour == "reverse-psychology":
            q = [1.0 if a != rec else 0.0 for a in (0, 1)]
        elif behaviour == "disuse":
            best = 0 if rm[0] >= rm[1] else 1
            q = [1.0 if a == best else 0.0 for a in (0, 1)]
        return [t * (a == rec) + (1.0 - t) * q[a] for a in (0, 1)]

    def success(d, a):  # pi_a (section 5), strict
        wh, wt = w_model, 1.0 - w_model
        if a == 0:
            return d * (wh * H < wt * C) + (1 - d) * (wt * C > 0)
        return d * (wh * H > wt * C) + (1 - d) * (wt * C < 0)

    V = [0.0] * (K + 1)  # V(t+1, n) for n = 0..t+1
    q0 = None
    for t in range(K - 1, -1, -1):
        d = s if t == 0 else d_prior
        rr = reward(w_robot, d)
        Vt = []
        for n in range(t + 1):
            tau = (alpha + n * vs) / (alpha + n * vs + beta + (t - n) * vf)
            Q = []
            for a in (0, 1):
                ph = human(tau, d, a)
                rho = ph[0] * rr[0] + ph[1] * rr[1]
                pi = success(d, a)
                Q.append(rho + gamma * (pi * V[n + 1] + (1 - pi) * V[n]))
            Vt.append(max(Q))
            if t == 0:
                q0 = Q
        V = Vt + [0.0]
    return q0


if __name__ == "__main__":
    theta = (60.0, 30.0, 15.0, 35.0)
    for K, s, b, wr, wm in [(40, 0.9, "disuse", 0.5, 0.9), (40, 0.9, "brd", 0.5, 0.9),
                            (40, 0.9, "reverse-psychology", 0.5, 0.9), (1, 0.3, "brd", 0.8, 0.8)]:
        th = theta if K == 40 else (3.0, 2.0, 1.0, 3.0)
        kappa = 0.2 if K == 40 else 0.0
        q = q_values(K, s, th, b, wr, wm, kappa=kappa)
        print(K, s, b, wr, wm, repr(q[0]), repr(q[1]), "recommendation", 1 if q[1] > q[0] else 0)
