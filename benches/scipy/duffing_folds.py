# Independent check of the Duffing folds: the extended system
# [y(T) - y0 = 0, det(Phi(T) - I) = 0] in (x0, v0, w), solved by Newton
# (finite-difference Jacobian) with DOP853 at rtol 1e-13 and the
# variational equations integrated alongside; the start from one-harmonic
# balance (A, w) given on the command line.
import numpy as np, sys
from scipy.integrate import solve_ivp
m, k, a, c, F0 = 1.0, 1.0, float(sys.argv[1]), 0.05, 0.1
def rhs(t, s, w):
    x, v = s[0], s[1]
    P = s[2:].reshape(2, 2)
    acc = (F0*np.cos(w*t) - c*v - k*x - a*x**3)/m
    J = np.array([[0, 1], [(-k - 3*a*x*x)/m, -c/m]])
    return np.concatenate([[v, acc], (J @ P).ravel()])
def extended(u):
    y0, w = u[:2], u[2]
    s = solve_ivp(rhs, (0, 2*np.pi/w), np.concatenate([y0, np.eye(2).ravel()]), args=(w,),
                  method='DOP853', rtol=1e-13, atol=1e-15)
    y1, P = s.y[:2, -1], s.y[2:, -1].reshape(2, 2)
    return np.concatenate([y1 - y0, [np.linalg.det(P - np.eye(2))]])
for guess in sys.argv[2:]:
    w, A = map(float, guess.split(','))
    phi = np.arctan2(c*w, k - m*w*w + 0.75*a*A*A)
    u = np.array([A*np.cos(phi), A*w*np.sin(phi), w])
    for it in range(30):
        r = extended(u)
        J = np.empty((3, 3))
        for j in range(3):
            h = 1e-7*max(1.0, abs(u[j]))
            e = np.zeros(3); e[j] = h
            J[:, j] = (extended(u + e) - r)/h
        du = np.linalg.solve(J, -r)
        u = u + du
        if np.abs(du).max() < 1e-13:
            break
    print("fold w = %.12f  (x0 = %.10f, v0 = %.10f, %d iterations)" % (u[2], u[0], u[1], it + 1))
