#!/usr/bin/env python3
"""Stability of ROS34PW2 (sim/integrate/rosenbrock.cpp) with an approximate Jacobian.

A W-method uses a matrix J~ in its stage solves in place of the Jacobian J. On the test equation
y' = lambda y with J~ = mu, one step multiplies y by R(h lambda, h mu). The contacts' stiffness in
rosenbrock's block-diagonal Jacobian (docs/MODEL.md D74) is a bound on each contact mode's
eigenvalue: lambda / mu lies in [0, 1] with the bound 2 K_d, in [0, 2] with the blocks' own part
K_d alone. This prints |R| over h mu for each ratio lambda / mu: above 1 the mode grows.
Run: /usr/bin/python3 bench/w_stability.py   (numpy, from python3-numpy)
"""
import numpy as np

g = 4.3586652150845900e-01
A = np.array([[0, 0, 0, 0],
              [8.7173304301691801e-01, 0, 0, 0],
              [8.4457060015369423e-01, -1.1299064236484185e-01, 0, 0],
              [0, 0, 1, 0]])
G = np.array([[g, 0, 0, 0],
              [-8.7173304301691801e-01, g, 0, 0],
              [-9.0338057013044082e-01, 5.4180672388095326e-02, g, 0],
              [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, g]])
b = np.array([2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, 4.3586652150845900e-01])
Gi = np.linalg.inv(G)
a = A @ Gi
c = np.diag(np.diag(Gi)) - Gi
m = b @ Gi


def R(z, w):
    """One step's factor: (1/g - w) U_i = z (1 + sum a_ij U_j) + sum c_ij U_j; y1 = 1 + sum m_i U_i."""
    U = []
    for i in range(4):
        rhs = z * (1 + sum(a[i, j] * U[j] for j in range(i))) + sum(c[i, j] * U[j] for j in range(i))
        U.append(rhs / (1 / g - w))
    return 1 + sum(m[i] * U[i] for i in range(4))


ws = [-0.1, -1, -3, -10, -30, -100, -1e3, -1e5]
print("|R(h lambda, h mu)| of ROS34PW2; columns: h mu")
print("lambda/mu " + " ".join("%8g" % w for w in ws))
for ratio in [0, 0.25, 0.5, 0.75, 1, 1.25, 1.5, 1.75, 2, 2.5, 3]:
    print("%9.2f " % ratio + " ".join("%8.3f" % abs(R(ratio * w, w)) for w in ws))
