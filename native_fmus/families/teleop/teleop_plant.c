/* teleop_plant.c - RK4 over the held input with the friction and event rules of teleop_plant.h. */
#include "teleop_plant.h"

#include <math.h>

#define BISECTIONS 40

static double sign(double v) { return (v > 0.0) - (v < 0.0); }

fmi2Status plant_check(const FmuInstance *fmu, const Plant *p) {
    const struct { const char *name; double value; int strict; } checks[] = {
        {"m", p->m, 1}, {"hInt", p->hInt, 1}, {"b", p->b, 0}, {"mu", p->mu, 0}};
    for (size_t i = 0; i < sizeof checks / sizeof checks[0]; i++) {
        double x = checks[i].value;
        if (checks[i].strict ? !(x > 0.0) : !(x >= 0.0)) {
            fmu_log(fmu, fmi2Error, "parameter %s = %g must be %s", checks[i].name, x,
                    checks[i].strict ? "> 0" : ">= 0");
            return fmi2Error;
        }
    }
    return fmi2OK;
}

/* Friction direction for a step starting at (x, v): 0 means sticking. */
static double direction(const Plant *p, double t, double tau, double x, double v) {
    if (v != 0.0 || p->mu == 0.0) return sign(v);
    double f = tau + p->force(p->model, t, x, v);
    return fabs(f) <= p->mu ? 0.0 : sign(f);
}

static double accel(const Plant *p, double t, double tau, double x, double v, double d) {
    return (tau + p->force(p->model, t, x, v) - p->b * v - p->mu * d) / p->m;
}

static int contact(const Plant *p, double x, double v) {
    return p->contact != NULL ? p->contact(p->model, x, v) : 0;
}

static double acceleration(const Plant *p, double t, double tau, double x, double v) {
    double d = direction(p, t, tau, x, v);
    if (v == 0.0 && d == 0.0 && p->mu > 0.0) return 0.0;
    return accel(p, t, tau, x, v, d);
}

/* One classical RK4 step of dt; the external force's time argument is
 * held at t (a profile in time is constant over the internal step). */
static void rk4(const Plant *p, double t, double dt, double tau, double d, double x0, double v0, double *x,
                double *v) {
    double k1x = v0, k1v = accel(p, t, tau, x0, v0, d);
    double k2x = v0 + 0.5 * dt * k1v, k2v = accel(p, t, tau, x0 + 0.5 * dt * k1x, k2x, d);
    double k3x = v0 + 0.5 * dt * k2v, k3v = accel(p, t, tau, x0 + 0.5 * dt * k2x, k3x, d);
    double k4x = v0 + dt * k3v, k4v = accel(p, t, tau, x0 + dt * k3x, k4x, d);
    *x = x0 + dt / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    *v = v0 + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

/* Did something happen between the start (piece c0, direction d) and (x, v)? */
static int event(const Plant *p, int c0, double d, double x, double v) {
    return contact(p, x, v) != c0 || (p->mu > 0.0 && sign(v) != d);
}

/* Advance from (t, x, v) by at most dt; returns the time actually advanced
 * (less than dt when an event cuts the step). */
static double advance_once(const Plant *p, double t, double dt, double tau, double *x, double *v) {
    double x0 = *x, v0 = *v;
    double d = direction(p, t, tau, x0, v0);
    if (v0 == 0.0 && d == 0.0 && p->mu > 0.0) return dt; /* sticking */
    int c0 = contact(p, x0, v0);
    double xn, vn;
    rk4(p, t, dt, tau, d, x0, v0, &xn, &vn);
    double used = dt;
    if (event(p, c0, d, xn, vn)) {
        /* Bisect for the first instant of the event; step to just past it. */
        double lo = 0.0, hi = dt;
        for (int i = 0; i < BISECTIONS && hi - lo > 1e-12 * dt; i++) {
            double mid = 0.5 * (lo + hi), xm, vm;
            rk4(p, t, mid, tau, d, x0, v0, &xm, &vm);
            if (event(p, c0, d, xm, vm)) {
                hi = mid;
                xn = xm;
                vn = vm;
            } else {
                lo = mid;
            }
        }
        used = hi;
    }
    if (p->mu > 0.0 && sign(vn) != d) vn = 0.0; /* friction stopped the arm */
    *x = xn;
    *v = vn;
    return used;
}

static void advance(const Plant *p, double t, double h, double tau, double *x, double *v, long n) {
    double dt = h / (double)n;
    for (long j = 0; j < n; j++) {
        double tj = t + (double)j * dt, done = 0.0;
        /* Events cut the internal step into pieces; a piece shorter than
         * 1e-12 dt still counts, so this always ends. */
        while (done < dt * (1.0 - 1e-12)) done += fmax(advance_once(p, tj, dt - done, tau, x, v), 1e-12 * dt);
    }
}

void plant_start(const Plant *p, double t, double tau, double x0, double v0, double *x, double *v, double *a) {
    *x = x0;
    *v = v0;
    *a = acceleration(p, t, tau, *x, *v);
}

fmi2Status plant_step(const FmuInstance *fmu, const Plant *p, double t, double h, double tau, double *x, double *v,
                      double *a) {
    double steps = ceil(h / p->hInt - 1e-9);
    /* Bounded before the conversion to long, which is undefined beyond LONG_MAX. */
    if (!(steps <= (double)FMU_MAX_UPDATES)) {
        fmu_log(fmu, fmi2Error,
                "fmi2DoStep: parameter hInt = %g: a communication step of h = %.15g needs %.3g internal steps, more "
                "than the %ld allowed in one doStep",
                p->hInt, h, steps, FMU_MAX_UPDATES);
        return fmi2Error;
    }
    advance(p, t, h, tau, x, v, steps < 1.0 ? 1 : (long)steps);
    *a = acceleration(p, t + h, tau, *x, *v);
    return fmi2OK;
}
