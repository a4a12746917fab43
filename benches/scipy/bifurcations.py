# Independent check of the period doubling and Neimark-Sacker points that
# `vib frf --nonlinear` locates (tests/cli/periodic.rs):
#   examples/escape_oscillator.vib  x'' + 0.1x' + x - x^2 = 0.07 cos(w t):
#       a real multiplier through -1 (brentq on det(Phi + I));
#   examples/nonlinear_absorber.vib  (machine m1 = 1, k1 = 1, c1 = 0.01;
#       absorber m2 = 0.05 on k2 = 0.04535, k3 = 0.5 (cubic), c2 = 0.012;
#       F0 = 0.04 on the machine): a complex pair through the unit circle
#       twice (brentq on max |mu| - 1).
# Shooting: Newton on y(T) - y0 with the variational equations, SciPy
# solve_ivp DOP853 at rtol 1e-12; the orbit followed in w by Newton from
# the linear solution at the first w (the absorber's first through the
# force, see there). Prints the located w and multipliers (about 20 s).
import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def shooter(aug, d):
    def flow(y, w):
        s = solve_ivp(aug, (0, 2*np.pi/w), np.concatenate([y, np.eye(d).ravel()]),
                      args=(w,), method='DOP853', rtol=1e-12, atol=1e-14)
        return s.y[:d, -1], s.y[d:, -1].reshape(d, d)

    def orbit(y, w):
        for _ in range(40):
            yT, P = flow(y, w)
            dy = np.linalg.solve(P - np.eye(d), -(yT - y))
            y = y + dy
            if np.abs(dy).max() < 1e-11:
                break
        return y, flow(y, w)[1]
    return orbit


def locate(orbit, y, path, bracket, test):
    for w in path:
        y, _ = orbit(y, w)
    state = {'y': y}

    def g(w):
        state['y'], P = orbit(state['y'], w)
        state['mu'] = np.linalg.eigvals(P)
        return test(P, state['mu'])
    w = brentq(g, *bracket, xtol=1e-12)
    return w, state['mu'], state['y']


def escape():
    k, b, c, F = 1, 1, 0.1, 0.07

    def aug(t, s, w):
        x, v = s[:2]
        P = s[2:].reshape(2, 2)
        J = np.array([[0, 1], [-k + 2*b*x, -c]])
        return np.concatenate([[v, F*np.cos(w*t) - c*v - k*x + b*x*x], (J @ P).ravel()])
    w0 = 1.1
    X = F/(k - w0*w0 + 1j*c*w0)
    y = np.array([X.real, (1j*w0*X).real])
    w, mu, _ = locate(shooter(aug, 2), y, np.linspace(1.1, 0.78, 33), (0.77, 0.755),
                      lambda P, mu: np.linalg.det(P + np.eye(2)))
    print("escape oscillator: period doubling at w = %.10f, multipliers %s" % (w, mu))


def absorber():
    m1, k1, c1, m2, k2, k3, c2 = 1, 1, 0.01, 0.05, 0.04535, 0.5, 0.012
    force = [0.04]

    def aug(t, s, w):
        x1, x2, v1, v2 = s[0], s[1], s[2], s[3]
        e, ev = x2 - x1, v2 - v1
        joint = k2*e + k3*e**3 + c2*ev
        ke = k2 + 3*k3*e*e
        J = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                      [(-k1 - ke)/m1, ke/m1, (-c1 - c2)/m1, c2/m1],
                      [ke/m2, -ke/m2, c2/m2, -c2/m2]])
        out = np.empty(20)
        out[:4] = v1, v2, (force[0]*np.cos(w*t) - k1*x1 - c1*v1 + joint)/m1, -joint/m2
        out[4:] = (J @ s[4:].reshape(4, 4)).ravel()
        return out
    # At w = 1.05 the absorber's cubic spring is far from linear (the linear
    # steady state is no Newton start), so: the linear state at a tenth of the
    # force, the orbit followed in F up to 0.04, then in w by Newton in steps
    # of 0.005 (no folds on this stretch), each Newton close to its orbit.
    w0 = 1.05
    M = np.diag([m1, m2])
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    C = np.array([[c1 + c2, -c2], [-c2, c2]])
    X = np.linalg.solve(K - w0*w0*M + 1j*w0*C, [0.004, 0])
    y = np.concatenate([X.real, (1j*w0*X).real])
    orbit = shooter(aug, 4)
    for f in np.linspace(0.004, 0.04, 10):
        force[0] = f
        y, _ = orbit(y, w0)
    circle = lambda P, mu: np.abs(mu).max() - 1
    w1, mu1, y = locate(orbit, y, np.arange(1.05, 1.1405, 0.005), (1.14, 1.146), circle)
    print("absorber: Neimark-Sacker at w = %.10f, multipliers %s" % (w1, mu1))
    w2, mu2, _ = locate(orbit, y, np.arange(1.15, 1.2705, 0.005), (1.27, 1.276), circle)
    print("absorber: Neimark-Sacker at w = %.10f, multipliers %s" % (w2, mu2))


escape()
absorber()
