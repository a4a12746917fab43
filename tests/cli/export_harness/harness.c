/* RK4 over an exported model, as vib's fixed-step RK4: one row per step,
 * "t,state...,T,V" with 17 significant digits. MODEL is the exported file. */
#include <stdio.h>
#include MODEL

int main(int argc, char **argv)
{
    if (argc != 3) {
        return 2;
    }
    double dt = 0.0, t_end = 0.0;
    if (sscanf(argv[1], "%lf", &dt) != 1 || sscanf(argv[2], "%lf", &t_end) != 1) {
        return 2;
    }
    vib_params p = vib_default_params();
    double y[VIB_STATE_SIZE], k1[VIB_STATE_SIZE], k2[VIB_STATE_SIZE], k3[VIB_STATE_SIZE],
        k4[VIB_STATE_SIZE], tmp[VIB_STATE_SIZE];
    vib_initial_state(y);
    long steps = (long)(t_end / dt + 0.5);
    for (long step = 0; step <= steps; ++step) {
        double t = (double)step * dt;
        double T = 0.0, V = 0.0;
#ifdef VIB_ENERGY_TAKES_T
        vib_energy(y, &p, &T, &V, t);
#else
        vib_energy(y, &p, &T, &V);
#endif
        printf("%.17g", t);
        for (int i = 0; i < VIB_STATE_SIZE; ++i) {
            printf(",%.17g", y[i]);
        }
        printf(",%.17g,%.17g\n", T, V);
        if (step == steps) {
            break;
        }
        int bad = vib_rhs(t, y, k1, &p);
        for (int i = 0; i < VIB_STATE_SIZE; ++i) tmp[i] = y[i] + 0.5 * dt * k1[i];
        bad |= vib_rhs(t + 0.5 * dt, tmp, k2, &p);
        for (int i = 0; i < VIB_STATE_SIZE; ++i) tmp[i] = y[i] + 0.5 * dt * k2[i];
        bad |= vib_rhs(t + 0.5 * dt, tmp, k3, &p);
        for (int i = 0; i < VIB_STATE_SIZE; ++i) tmp[i] = y[i] + dt * k3[i];
        bad |= vib_rhs(t + dt, tmp, k4, &p);
        if (bad) {
            fprintf(stderr, "vib_rhs: singular mass matrix at t = %g\n", t);
            return 1;
        }
        for (int i = 0; i < VIB_STATE_SIZE; ++i) {
            y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    return 0;
}
