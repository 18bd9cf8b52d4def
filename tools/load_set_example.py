#!/usr/bin/env python3
"""Load a tube set file from Python (numpy; SciPy for the exact zonotope test) and check a
nominal state, a nominal input and a state error against it. Run from the repository root:
`python3 tools/load_set_example.py`. Shown in docs/set-file.md."""
import json
import numpy as np

with open("sets/gao2014.tube.json") as f:
    s = json.load(f)

K = np.array(s["gain"]["k"])                      # u = ū + K (ξ − ξ̄)
A_state, b_state = np.array(s["tightened"]["state"]["a"]), np.array(s["tightened"]["state"]["b"])
A_input, b_input = np.array(s["tightened"]["input"]["a"]), np.array(s["tightened"]["input"]["b"])

# a nominal state ξ̄ = (vy_p, vx_p, yaw_rate, e_psi, e_y, s) and input ū = (β_xf, β_yf, β_r)
xi_bar = np.array([0.1, 13.9, 0.05, 0.02, 1.0, 40.0])
u_bar = np.array([0.0, 0.2, 0.0])
print("ξ̄ in Ξ̄:", bool(np.all(A_state @ xi_bar <= b_state)))
print("ū in Ū:", bool(np.all(A_input @ u_bar <= b_input)))

# is an error e = ξ − ξ̄ inside the tube? Z = Π_b (c_b ⊕ G_b [−1, 1]^m): check its outer bound
e = np.array([0.05, 0.02, 0.01, 0.005, 0.1, 0.02])
H, h = np.array(s["tube"]["h"]["a"]), np.array(s["tube"]["h"]["b"])
print("e in the outer bound of Z:", bool(np.all(H @ e <= h)))
print("tube half-widths:", np.round(s["tube"]["box_radius"], 4))

# exact membership: e_b = c_b + G_b x with ‖x‖_∞ ≤ 1, one small LP per block (SciPy)
from scipy.optimize import linprog
def in_zonotope(block, e):
    G, c = np.array(block["generators"]), np.array(block["center"])
    eb = e[block["states"]]
    r = linprog(np.zeros(G.shape[1]), A_eq=G, b_eq=eb - c, bounds=[(-1, 1)] * G.shape[1])
    return r.status == 0
print("e in Z:", all(in_zonotope(b, e) for b in s["tube"]["blocks"]))
