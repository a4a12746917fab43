# Independent checks of analyze's honesty notes (crates/vib-core/src/analysis/
# periodic/tests.rs), SciPy only (DOP853 at rtol 1e-12, fsolve shooting):
#   examples/duffing_softening.vib  x'' + 0.05x' + x - 0.5x^3 = 0.1 cos t:
#       the steady state at w = 1 from rest (400 periods, then shooting):
#       max |x| = 0.6298598261 (vib: reached sweeping down, 0.62986 m);
#   examples/escape_oscillator.vib  x'' + 0.1x' + x - x^2 = 0.07 cos 0.8t:
#       two stable states, from rest and from (x, x') = (-0.5, 0):
#       0.2153903620 and 0.7963622412 (vib: the hysteresis-band note);
#   examples/coupled_pendulums.vib  (m = l = 1, g = 9.81, kc = 2): in phase
#       from 60 deg 4 sqrt(l/g) K(sin^2 30 deg) = 2.152874666881 s; out of
#       phase from 30 deg the energy integral, 1.711506094132 s;
#   examples/double_pendulum.vib  mode 2 at theta2 amplitude 0.18123 rad:
#       T = 1.117997 s (vib backbone --mode 2: 1.1179955 there).
# About 40 s.
import numpy as np
from scipy.integrate import solve_ivp, quad
from scipy.optimize import fsolve, brentq
from scipy.special import ellipk


def steady(f, T, start, periods):
    """The periodic orbit reached from `start`: max |x| over a period, or None."""
    flow = lambda y0, dense=False: solve_ivp(f, (0, T), y0, method='DOP853', rtol=1e-12,
                                              atol=1e-14, dense_output=dense)
    y = np.array(start, float)
    for _ in range(periods):
        y = flow(y).y[:, -1]
        if not np.all(np.abs(y) < 5):
            return None
    y = fsolve(lambda y0: flow(y0).y[:, -1] - y0, y, xtol=1e-14)
    s = flow(y, True)
    tt = np.linspace(0, T, 100001)
    i = np.argmax(np.abs(s.sol(tt)[0]))
    tz = brentq(lambda t: s.sol(t)[1], tt[max(i - 5, 0)], tt[min(i + 5, len(tt) - 1)], xtol=1e-15)
    return abs(s.sol(tz)[0])


soft = lambda t, y: [y[1], 0.1*np.cos(t) - 0.05*y[1] - y[0] + 0.5*y[0]**3]
print("softening Duffing, w = 1, from rest: %.10f" % steady(soft, 2*np.pi, [0, 0], 400))
w = 0.8
escape = lambda t, y: [y[1], 0.07*np.cos(w*t) - 0.1*y[1] - y[0] + y[0]**2]
for start in ([0, 0], [-0.5, 0]):
    print("escape oscillator, w = 0.8, from", start, ": %.10f" % steady(escape, 2*np.pi/w, start, 300))

g, kc = 9.81, 2.0
print("coupled pendulums in phase, 60 deg: %.12f" % (4/np.sqrt(g)*ellipk(np.sin(np.pi/6)**2)))
U = lambda th: g*(1 - np.cos(th)) + kc*th**2
th0 = np.pi/6
half, _ = quad(lambda p: th0*np.cos(p)/np.sqrt(2*(U(th0) - U(th0*np.sin(p)))), 0, np.pi/2,
               epsabs=1e-14, epsrel=1e-14, limit=200)
print("coupled pendulums out of phase, 30 deg: %.12f" % (4*half))


def double(t, y):
    a, b, wa, wb = y
    d = a - b
    M = np.array([[2.0, np.cos(d)], [np.cos(d), 1.0]])
    r = np.array([-np.sin(d)*wb**2 - 2*g*np.sin(a), np.sin(d)*wa**2 - g*np.sin(b)])
    acc = np.linalg.solve(M, r)
    return [wa, wb, acc[0], acc[1]]


A = 0.18123
def rest_again(u):
    s = solve_ivp(double, (0, u[1]/2), [u[0], -A, 0, 0], method='DOP853', rtol=1e-12, atol=1e-14)
    return s.y[2:, -1]
u = fsolve(rest_again, [0.128, 1.118], xtol=1e-13)
print("double pendulum mode 2 at theta2 = %.5f: T = %.8f" % (A, u[1]))
