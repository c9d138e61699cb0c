/*
 * fmu_driver - drive one FMU binary from C, without an importer in between.
 *
 *   fmu_driver LIB.so GUID [--real VR=X] [--int VR=N] [--string VR=S]
 *              [--cycles N] [--steps N] [--h H] [--fail-alloc N]
 *
 * GUID "-" reads it from the modelDescription.xml next to LIB.so (the build
 * tree) or two directories up (an extracted FMU); so does a VR given as a
 * variable's name (--string publicFile=KEY.pub). A binary exporting the FMI
 * 3.0 functions instead of FMI 2.0's is driven through them (the same life
 * cycle: fmi3InstantiateCoSimulation, fmi3EnterInitializationMode, ...,
 * GUID = instantiationToken); --fail-alloc needs FMI 2.0's allocator callback.
 * Each of N cycles (default 1) instantiates, sets the given values,
 * initializes, takes `steps` doSteps of h (default 10 steps of 0.01),
 * terminates and frees. With one cycle it prints the median and mean time
 * per doStep in microseconds as JSON; with more it only exercises the life
 * cycle (leak checks under valgrind). Exit status 0 only if every call
 * returned fmi2OK.
 *
 * --fail-alloc N instead runs N+1 life cycles, the first with an allocator
 * that never fails, the k-th after it with one whose k-th call fails (calloc
 * returns NULL), and prints which of them got a NULL instance, e.g.
 * {"instantiate_allocations": 5, "null_instances": [1, 2, 3, 4, 5]}. A cycle
 * with an instance runs as above, errors allowed: the FMU must fail cleanly.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2_functions.h"
#include "fmi3_functions.h"

#define MAX_SETS 32

typedef struct {
    char kind; /* 'r', 'i', 's' */
    fmi2ValueReference vr;
    const char *key; /* what came before '=': the VR, or a variable's name */
    const char *value;
} Setting;

typedef struct {
    fmi2Component (*instantiate)(fmi2String, fmi2Type, fmi2String, fmi2String, const fmi2CallbackFunctions *,
                                 fmi2Boolean, fmi2Boolean);
    void (*free_instance)(fmi2Component);
    fmi2Status (*setup)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
    fmi2Status (*enter_init)(fmi2Component);
    fmi2Status (*exit_init)(fmi2Component);
    fmi2Status (*set_real)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
    fmi2Status (*set_integer)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]);
    fmi2Status (*set_string)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2String[]);
    fmi2Status (*do_step)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
    fmi2Status (*terminate)(fmi2Component);
} Api;

/* The allocator of --fail-alloc: fails on call number fail_at (0: never). */
static long alloc_calls, fail_at;

static void *failing_calloc(size_t n, size_t size) {
    return ++alloc_calls == fail_at ? NULL : calloc(n, size);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status, fmi2String category,
                   fmi2String message, ...) {
    (void)env;
    fprintf(stderr, "[%s] %s (%d): %s\n", name, category, (int)status, message);
}

/* ---- FMI 3.0 behind the same Api ------------------------------------------ */

static struct {
    fmi3Instance (*instantiate)(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3Boolean,
                                fmi3Boolean, const fmi3ValueReference[], size_t, fmi3InstanceEnvironment,
                                fmi3LogMessageCallback, fmi3IntermediateUpdateCallback);
    void (*free_instance)(fmi3Instance);
    fmi3Status (*enter_init)(fmi3Instance, fmi3Boolean, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Float64);
    fmi3Status (*exit_init)(fmi3Instance);
    fmi3Status (*set_float64)(fmi3Instance, const fmi3ValueReference[], size_t, const fmi3Float64[], size_t);
    fmi3Status (*set_int32)(fmi3Instance, const fmi3ValueReference[], size_t, const fmi3Int32[], size_t);
    fmi3Status (*set_string)(fmi3Instance, const fmi3ValueReference[], size_t, const fmi3String[], size_t);
    fmi3Status (*do_step)(fmi3Instance, fmi3Float64, fmi3Float64, fmi3Boolean, fmi3Boolean *, fmi3Boolean *,
                          fmi3Boolean *, fmi3Float64 *);
    fmi3Status (*terminate)(fmi3Instance);
} fmi3;
/* FMI 3.0 sets up the experiment when it enters initialization mode. */
static struct { fmi2Boolean tol_defined, stop_defined; fmi2Real tol, start, stop; } experiment;

static void log3(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
    (void)env;
    fprintf(stderr, "[driver] %s (%d): %s\n", category, (int)status, message);
}

static fmi2Component instantiate3(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                                  const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)type, (void)cb;
    return fmi3.instantiate(name, guid, resources, visible, logging, false, false, NULL, 0, NULL, log3, NULL);
}

static fmi2Status setup3(fmi2Component c, fmi2Boolean tol_defined, fmi2Real tol, fmi2Real start,
                         fmi2Boolean stop_defined, fmi2Real stop) {
    (void)c;
    experiment.tol_defined = tol_defined, experiment.tol = tol, experiment.start = start;
    experiment.stop_defined = stop_defined, experiment.stop = stop;
    return fmi2OK;
}

static fmi2Status enter_init3(fmi2Component c) {
    return (fmi2Status)fmi3.enter_init(c, experiment.tol_defined, experiment.tol, experiment.start,
                                       experiment.stop_defined, experiment.stop);
}

static fmi2Status exit_init3(fmi2Component c) { return (fmi2Status)fmi3.exit_init(c); }
static fmi2Status terminate3(fmi2Component c) { return (fmi2Status)fmi3.terminate(c); }
static void free_instance3(fmi2Component c) { fmi3.free_instance(c); }

static fmi2Status set_real3(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real x[]) {
    return (fmi2Status)fmi3.set_float64(c, vr, n, x, n);
}

static fmi2Status set_integer3(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer x[]) {
    return (fmi2Status)fmi3.set_int32(c, vr, n, x, n);
}

static fmi2Status set_string3(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String x[]) {
    return (fmi2Status)fmi3.set_string(c, vr, n, x, n);
}

static fmi2Status do_step3(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_set) {
    fmi3Boolean event = false, terminate = false, early = false;
    fmi3Float64 last = t;
    return (fmi2Status)fmi3.do_step(c, t, h, no_set != fmi2False, &event, &terminate, &early, &last);
}

static int load3(Api *api, void *lib) {
    struct { void **slot; const char *name; } syms[] = {
        {(void **)&fmi3.instantiate, "fmi3InstantiateCoSimulation"},
        {(void **)&fmi3.free_instance, "fmi3FreeInstance"},
        {(void **)&fmi3.enter_init, "fmi3EnterInitializationMode"},
        {(void **)&fmi3.exit_init, "fmi3ExitInitializationMode"}, {(void **)&fmi3.set_float64, "fmi3SetFloat64"},
        {(void **)&fmi3.set_int32, "fmi3SetInt32"}, {(void **)&fmi3.set_string, "fmi3SetString"},
        {(void **)&fmi3.do_step, "fmi3DoStep"}, {(void **)&fmi3.terminate, "fmi3Terminate"},
    };
    for (size_t i = 0; i < sizeof syms / sizeof syms[0]; i++) {
        *syms[i].slot = dlsym(lib, syms[i].name);
        if (*syms[i].slot == NULL) {
            fprintf(stderr, "fmu_driver: %s not exported\n", syms[i].name);
            return -1;
        }
    }
    *api = (Api){instantiate3, free_instance3, setup3, enter_init3, exit_init3, set_real3, set_integer3,
                 set_string3, do_step3, terminate3};
    return 0;
}

static int load(Api *api, void *lib) {
    if (dlsym(lib, "fmi2Instantiate") == NULL && dlsym(lib, "fmi3InstantiateCoSimulation") != NULL)
        return load3(api, lib);
    struct { void **slot; const char *name; } syms[] = {
        {(void **)&api->instantiate, "fmi2Instantiate"}, {(void **)&api->free_instance, "fmi2FreeInstance"},
        {(void **)&api->setup, "fmi2SetupExperiment"}, {(void **)&api->enter_init, "fmi2EnterInitializationMode"},
        {(void **)&api->exit_init, "fmi2ExitInitializationMode"}, {(void **)&api->set_real, "fmi2SetReal"},
        {(void **)&api->set_integer, "fmi2SetInteger"}, {(void **)&api->set_string, "fmi2SetString"},
        {(void **)&api->do_step, "fmi2DoStep"}, {(void **)&api->terminate, "fmi2Terminate"},
    };
    for (size_t i = 0; i < sizeof syms / sizeof syms[0]; i++) {
        *syms[i].slot = dlsym(lib, syms[i].name);
        if (*syms[i].slot == NULL) {
            fprintf(stderr, "fmu_driver: %s not exported\n", syms[i].name);
            return -1;
        }
    }
    return 0;
}

static int apply(const Api *api, fmi2Component c, const Setting *s) {
    if (s->kind == 'r') {
        fmi2Real x = strtod(s->value, NULL);
        return api->set_real(c, &s->vr, 1, &x);
    }
    if (s->kind == 'i') {
        fmi2Integer n = (fmi2Integer)strtol(s->value, NULL, 10);
        return api->set_integer(c, &s->vr, 1, &n);
    }
    return api->set_string(c, &s->vr, 1, &s->value);
}

/* The whole modelDescription.xml beside or above lib (malloc'd), or NULL. */
static char *read_description(const char *lib) {
    static const char *const places[] = {"modelDescription.xml", "../../modelDescription.xml"};
    const char *slash = strrchr(lib, '/');
    int dirlen = slash != NULL ? (int)(slash - lib) : 1;
    const char *dir = slash != NULL ? lib : ".";
    for (size_t i = 0; i < sizeof places / sizeof places[0]; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%.*s/%s", dirlen, dir, places[i]);
        FILE *f = fopen(path, "r");
        if (f == NULL) continue;
        char *text = NULL;
        long n = fseek(f, 0, SEEK_END) == 0 ? ftell(f) : -1;
        if (n >= 0 && fseek(f, 0, SEEK_SET) == 0 && (text = malloc((size_t)n + 1)) != NULL) {
            text[fread(text, 1, (size_t)n, f)] = '\0';
        }
        fclose(f);
        if (text != NULL) return text;
    }
    fprintf(stderr, "fmu_driver: no modelDescription.xml beside %s\n", lib);
    return NULL;
}

/* The value of attribute `attr` after `from` in xml, copied into out. */
static int attribute(const char *from, const char *attr, char *out, size_t len) {
    char key[64];
    snprintf(key, sizeof key, "%s=\"", attr);
    const char *a = from != NULL ? strstr(from, key) : NULL;
    const char *end = a != NULL ? strchr(a + strlen(key), '"') : NULL;
    if (end == NULL || (size_t)(end - a - strlen(key)) >= len) return -1;
    snprintf(out, len, "%.*s", (int)(end - a - strlen(key)), a + strlen(key));
    return 0;
}

/* The value reference of the variable called name: the attribute of the element that names it
 * and has one (an FMI 2.0 ScalarVariable, an FMI 3.0 Float64, ...; units and tools have names too). */
static int value_reference(const char *xml, const char *name, size_t name_len, fmi2ValueReference *vr) {
    char key[256], text[32];
    if (name_len == 0 || name_len + 9 >= sizeof key) {
        fprintf(stderr, "fmu_driver: a variable name of %zu characters (expected 1 to %zu)\n", name_len,
                sizeof key - 10);
        return -1;
    }
    snprintf(key, sizeof key, " name=\"%.*s\"", (int)name_len, name);
    for (const char *at = strstr(xml, key); at != NULL; at = strstr(at + 1, key)) {
        const char *start = at;
        while (start > xml && *start != '<') start--;
        const char *end = strchr(at, '>');
        const char *ref = strstr(start, " valueReference=\"");
        if (end == NULL) break;
        if (ref == NULL || ref > end || attribute(ref, "valueReference", text, sizeof text) != 0) continue;
        *vr = (fmi2ValueReference)strtoul(text, NULL, 10);
        return 0;
    }
    fprintf(stderr, "fmu_driver: no variable '%.*s' in the model description\n", (int)name_len, name);
    return -1;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One life cycle: 0 when every call returned fmi2OK, -1 when instantiation
 * returned NULL, 1 when a later call failed. `times` (steps entries, or
 * NULL) receives the microseconds of each doStep. */
static int cycle(const Api *api, const char *guid, const fmi2CallbackFunctions *cb, const Setting *sets, int nsets,
                 long steps, double h, double *times) {
    fmi2Component c = api->instantiate("driver", fmi2CoSimulation, guid, "", cb, fmi2False, fmi2False);
    if (c == NULL) return -1;
    int failed = 0;
    for (int i = 0; i < nsets && !failed; i++) failed = apply(api, c, &sets[i]) != fmi2OK;
    failed = failed || api->setup(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
             api->enter_init(c) != fmi2OK || api->exit_init(c) != fmi2OK;
    for (long s = 0; s < steps && !failed; s++) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        failed = api->do_step(c, (double)s * h, h, fmi2True) != fmi2OK;
        clock_gettime(CLOCK_MONOTONIC, &t1);
        if (times != NULL)
            times[s] = (double)(t1.tv_sec - t0.tv_sec) * 1e6 + (double)(t1.tv_nsec - t0.tv_nsec) * 1e-3;
    }
    if (!failed) failed = api->terminate(c) != fmi2OK;
    api->free_instance(c);
    return failed;
}

/* --fail-alloc: see the top of the file. Exit status 0 unless the
 * unfailing cycle fails (a crash or leak is for the sanitizer/valgrind). */
static int fail_alloc_cycles(const Api *api, const char *guid, const Setting *sets, int nsets, long n, long steps,
                             double h) {
    const fmi2CallbackFunctions cb = {logger, failing_calloc, free, NULL, NULL};
    fail_at = 0;
    alloc_calls = 0;
    fmi2Component c = api->instantiate("driver", fmi2CoSimulation, guid, "", &cb, fmi2False, fmi2False);
    long needed = alloc_calls;
    if (c == NULL) return 1;
    api->free_instance(c);
    if (cycle(api, guid, &cb, sets, nsets, steps, h, NULL) != 0) return 1;
    printf("{\"instantiate_allocations\": %ld, \"null_instances\": [", needed);
    const char *sep = "";
    for (long k = 1; k <= n; k++) {
        fail_at = k;
        alloc_calls = 0;
        if (cycle(api, guid, &cb, sets, nsets, steps, h, NULL) == -1) {
            printf("%s%ld", sep, k);
            sep = ", ";
        }
    }
    printf("]}\n");
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: fmu_driver LIB.so GUID [--real VR=X] [--int VR=N] [--string VR=S] "
                        "[--cycles N] [--steps N] [--h H]\n");
        return 2;
    }
    Setting sets[MAX_SETS];
    int nsets = 0;
    long cycles = 1, steps = 10, fail_allocs = -1;
    double h = 0.01;
    for (int i = 3; i + 1 < argc; i += 2) {
        const char *opt = argv[i], *arg = argv[i + 1];
        if (strcmp(opt, "--cycles") == 0) {
            cycles = strtol(arg, NULL, 10);
        } else if (strcmp(opt, "--steps") == 0) {
            steps = strtol(arg, NULL, 10);
        } else if (strcmp(opt, "--fail-alloc") == 0) {
            fail_allocs = strtol(arg, NULL, 10);
        } else if (strcmp(opt, "--h") == 0) {
            h = strtod(arg, NULL);
        } else if (nsets < MAX_SETS && strchr(arg, '=') != NULL &&
                   (strcmp(opt, "--real") == 0 || strcmp(opt, "--int") == 0 || strcmp(opt, "--string") == 0)) {
            sets[nsets].kind = opt[2];
            sets[nsets].key = arg;
            sets[nsets].value = strchr(arg, '=') + 1;
            nsets++;
        } else {
            fprintf(stderr, "fmu_driver: bad option %s %s\n", opt, arg);
            return 2;
        }
    }
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (lib == NULL) {
        fprintf(stderr, "fmu_driver: %s\n", dlerror());
        return 1;
    }
    Api api;
    char guid[128];
    snprintf(guid, sizeof guid, "%s", argv[2]);
    int named = strcmp(argv[2], "-") == 0;
    for (int i = 0; i < nsets; i++)
        named |= sets[i].value - 1 == sets[i].key ||
                 strspn(sets[i].key, "0123456789") != (size_t)(sets[i].value - 1 - sets[i].key);
    char *xml = named ? read_description(argv[1]) : NULL;
    int bad = load(&api, lib) != 0 || (named && xml == NULL) ||
              (strcmp(argv[2], "-") == 0 && attribute(xml, "guid", guid, sizeof guid) != 0 &&
               attribute(xml, "instantiationToken", guid, sizeof guid) != 0);
    for (int i = 0; i < nsets && !bad; i++) {
        size_t key_len = (size_t)(sets[i].value - 1 - sets[i].key);
        if (key_len > 0 && strspn(sets[i].key, "0123456789") == key_len)
            sets[i].vr = (fmi2ValueReference)strtoul(sets[i].key, NULL, 10);
        else
            bad = value_reference(xml, sets[i].key, key_len, &sets[i].vr) != 0;
    }
    free(xml);
    if (bad) {
        dlclose(lib);
        return 1;
    }
    if (fail_allocs >= 0 && fmi3.instantiate != NULL) {
        fprintf(stderr, "fmu_driver: --fail-alloc needs an FMI 2.0 binary (FMI 3.0 has no allocator callback)\n");
        dlclose(lib);
        return 2;
    }
    if (fail_allocs >= 0) {
        int rc = fail_alloc_cycles(&api, guid, sets, nsets, fail_allocs, steps, h);
        dlclose(lib);
        return rc;
    }
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    double *times = calloc((size_t)(steps > 0 ? steps : 1), sizeof *times);
    int failed = times == NULL;
    for (long k = 0; k < cycles && !failed; k++) failed = cycle(&api, guid, &cb, sets, nsets, steps, h, times) != 0;
    if (!failed && cycles == 1 && steps > 0) {
        double mean = 0.0;
        for (long s = 0; s < steps; s++) mean += times[s] / (double)steps;
        qsort(times, (size_t)steps, sizeof *times, cmp_double);
        printf("{\"steps\": %ld, \"median_us\": %.4f, \"mean_us\": %.4f}\n", steps, times[steps / 2], mean);
    } else if (!failed) {
        printf("{\"cycles\": %ld}\n", cycles);
    }
    free(times);
    dlclose(lib);
    return failed ? 1 : 0;
}
