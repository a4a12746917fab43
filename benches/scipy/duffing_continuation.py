# SciPy shooting + pseudo-arclength continuation of the Duffing nonlinear
# FRF (k = m = 1, a = 0.5, c = 0.05, F0 = 0.1), w from 0.5 to 2 through the
# two folds: unknowns (x0, v0, w), residual y(2π/w) − y0 with the Jacobian
# from the variational equations (solve_ivp DOP853, rtol 1e-10), the
# tangent from the null vector, Newton on the bordered system, a fixed
# arclength step chosen to give about 200 points; folds by bisection on the
# tangent's w component. Prints the points, the folds and the time.
import numpy as np, time, sys
from scipy.integrate import solve_ivp
m, k, a, c, F0 = 1.0, 1.0, 0.5, 0.05, 0.1
def rhs(t, s, w):
    x, v = s[0], s[1]
    P = s[2:8].reshape(2, 3)
    acc = (F0*np.cos(w*t) - c*v - k*x - a*x**3)/m
    J = np.array([[0, 1], [(-k - 3*a*x*x)/m, -c/m]])
    dacc_dw = -F0*t*np.sin(w*t)/m
    dP = J @ P
    dP[1, 2] += dacc_dw
    return np.concatenate([[v, acc], dP.ravel()])
def G(u):
    y0, w = u[:2], u[2]
    T = 2*np.pi/w
    P0 = np.zeros((2, 3)); P0[0, 0] = P0[1, 1] = 1
    s = solve_ivp(rhs, (0, T), np.concatenate([y0, P0.ravel()]), args=(w,),
                  method='DOP853', rtol=1e-10, atol=1e-12)
    yT = s.y[:2, -1]; P = s.y[2:8, -1].reshape(2, 3)
    # d y(T)/dw includes dT/dw * f(T, y(T))
    f = rhs(T, np.concatenate([yT, np.zeros(6)]), w)[:2]
    P[:, 2] += f*(-T/w)
    J = P.copy(); J[0, 0] -= 1; J[1, 1] -= 1
    return yT - y0, J
def tangent(J, prev):
    A = np.vstack([J, prev]); b = np.array([0, 0, 1.0])
    t = np.linalg.solve(A, b); return t/np.linalg.norm(t)
def correct(u, t):
    x = u.copy()
    for _ in range(20):
        r, J = G(x)
        A = np.vstack([J, t]); b = -np.concatenate([r, [t @ (x - u)]])
        dx = np.linalg.solve(A, b); x += dx
        if np.abs(dx).max() < 1e-10: return x, J
    raise RuntimeError("no convergence")
start = time.process_time()
w0 = 0.5
X = F0/(k - m*w0**2 + 1j*w0*c)
u = np.array([X.real, (1j*w0*X).real, w0])
u, J = correct(u, np.array([0, 0, 1.0]))
t = tangent(J, np.array([0, 0, 1.0]))
ds = float(sys.argv[1]) if len(sys.argv) > 1 else 0.0135
points = [u]; folds = []
while u[2] < 2.0 and len(points) < 2000:
    un, Jn = correct(u + ds*t, t)
    tn = tangent(Jn, t)
    if np.sign(tn[2]) != np.sign(t[2]):
        lo, hi, ulo = 0.0, 1.0, u
        for _ in range(40):
            mid = 0.5*(lo + hi)
            um, Jm = correct(u + mid*(un - u), un - u)
            if np.sign(tangent(Jm, t)[2]) == np.sign(t[2]): lo = mid
            else: hi = mid
        folds.append(um[2])
    u, t = un, tn
    points.append(u)
elapsed = time.process_time() - start
print("points %d, folds %s, %.2f s" % (len(points), ["%.10f" % f for f in folds], elapsed))
