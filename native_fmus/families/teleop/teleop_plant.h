/*
 * teleop_plant.h - the 1-DOF arm of eqs (6)-(7), m a = tau + F(t, x, v) - b v
 * - mu sign(v), integrated by classical RK4 with a fixed internal step.
 * Shared by TeleopLocalPlant (F = f_m(t)) and TeleopRemotePlant (F = -f_s(x, v)).
 *
 * Friction, deterministic and simple: within one internal step the friction
 * direction d is frozen (d = sign(v) at the step start; at rest, d = sign of
 * the applied force F + tau). At rest with |tau + F| <= mu the arm sticks
 * (v stays exactly 0, a = 0). When v would change sign against d within a
 * step, the step is cut at that instant and v set to 0 (the arm stops; the
 * stick test decides what follows). With mu = 0 none of this applies.
 *
 * Events: an internal step is also cut where the model's `contact` function
 * changes value (the wall of the remote arm, whose damping force jumps at
 * contact), so RK4 never steps across a discontinuity of the right-hand side.
 * Each event instant is located by bisection on the RK4 step to 1e-12 of it.
 */
#ifndef ENCDYN_TELEOP_PLANT_H
#define ENCDYN_TELEOP_PLANT_H

#include "fmu.h"

/* External force F at time t (the start of the internal step) and state. */
typedef double (*PlantForce)(const void *model, double t, double x, double v);

/* Which smooth piece of the right-hand side (x, v) is in; NULL: only one. */
typedef int (*PlantContact)(const void *model, double x, double v);

typedef struct {
    double m, b, mu, hInt;
    PlantForce force;
    PlantContact contact;
    const void *model;
} Plant;

/* Check m > 0, b >= 0, mu >= 0, hInt > 0; log naming the parameter. */
fmi2Status plant_check(const FmuInstance *fmu, const Plant *p);
/* Every arm outputs its state (x, v) and the acceleration a of the ODE at
 * (t, x, v) with tau (0 while sticking). At the start of a run: (x0, v0) at t. */
void plant_start(const Plant *p, double t, double tau, double x0, double v0, double *x, double *v, double *a);
/* Advance (x, v) from t over h with tau held (ceil(h/hInt) equal RK4 steps); a at t + h.
 * fmi2Error (logged, naming hInt and h) when that is more than FMU_MAX_UPDATES steps. */
fmi2Status plant_step(const FmuInstance *fmu, const Plant *p, double t, double h, double tau, double *x, double *v,
                      double *a);

#endif
