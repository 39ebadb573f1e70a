/* Lifetime check of a packaged FMU's binary (scripts/leaks.sh): N cycles of
 * fmi2Instantiate -> fmi2SetupExperiment -> initialization -> steps (with an FMU state got,
 * serialized, deserialized, restored and freed) -> fmi2Terminate -> fmi2FreeInstance in one
 * process, printing the resident set size after each `report` cycles.
 *
 * usage: cycles LIB.so RESOURCE_URI GUID CYCLES REPORT_EVERY STEPS H
 * Exit status: 0 if every call returned fmi2OK, 1 otherwise. */
#include <dlfcn.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef void *C;
typedef int St;
typedef struct {
    void (*logger)(void *, const char *, int, const char *, const char *, ...);
    void *(*allocate)(size_t, size_t);
    void (*free_memory)(void *);
    void (*step_finished)(void *, int);
    void *env;
} Callbacks;

static int errors_logged = 0;

static void logger(void *env, const char *name, int status, const char *cat, const char *fmt, ...) {
    (void)env;
    if (status >= 3) {
        va_list ap;
        va_start(ap, fmt);
        fprintf(stderr, "[%s %s] ", name, cat);
        vfprintf(stderr, fmt, ap);
        fputc('\n', stderr);
        va_end(ap);
        errors_logged++;
    }
}

static void *sym(void *lib, const char *name) {
    void *p = dlsym(lib, name);
    if (!p) {
        fprintf(stderr, "missing symbol %s\n", name);
        exit(2);
    }
    return p;
}

static long rss_kib(void) {
    long pages = 0, resident = 0;
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f || fscanf(f, "%ld %ld", &pages, &resident) != 2) {
        if (f) fclose(f);
        return -1;
    }
    fclose(f);
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

#define CHECK(call)                                                           \
    do {                                                                      \
        St s_ = (call);                                                       \
        if (s_ != 0) {                                                        \
            fprintf(stderr, "cycle %d: %s returned %d\n", cycle, #call, s_);  \
            return 1;                                                         \
        }                                                                     \
    } while (0)

int main(int argc, char **argv) {
    if (argc != 8) {
        fprintf(stderr, "usage: %s LIB URI GUID CYCLES REPORT STEPS H\n", argv[0]);
        return 2;
    }
    int cycles = atoi(argv[4]), report = atoi(argv[5]), steps = atoi(argv[6]);
    double h = atof(argv[7]);
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        fprintf(stderr, "dlopen: %s\n", dlerror());
        return 2;
    }
    C (*instantiate)(const char *, int, const char *, const char *, const Callbacks *, int, int) =
        sym(lib, "fmi2Instantiate");
    void (*free_instance)(C) = sym(lib, "fmi2FreeInstance");
    St (*setup)(C, int, double, double, int, double) = sym(lib, "fmi2SetupExperiment");
    St (*enter)(C) = sym(lib, "fmi2EnterInitializationMode");
    St (*exit_init)(C) = sym(lib, "fmi2ExitInitializationMode");
    St (*do_step)(C, double, double, int) = sym(lib, "fmi2DoStep");
    St (*terminate)(C) = sym(lib, "fmi2Terminate");
    St (*get_real)(C, const unsigned *, size_t, double *) = sym(lib, "fmi2GetReal");
    St (*set_real)(C, const unsigned *, size_t, const double *) = sym(lib, "fmi2SetReal");
    St (*get_state)(C, void **) = sym(lib, "fmi2GetFMUstate");
    St (*set_state)(C, void *) = sym(lib, "fmi2SetFMUstate");
    St (*free_state)(C, void **) = sym(lib, "fmi2FreeFMUstate");
    St (*state_size)(C, void *, size_t *) = sym(lib, "fmi2SerializedFMUstateSize");
    St (*serialize)(C, void *, char *, size_t) = sym(lib, "fmi2SerializeFMUstate");
    St (*deserialize)(C, const char *, size_t, void **) = sym(lib, "fmi2DeSerializeFMUstate");

    Callbacks cb = {logger, NULL, NULL, NULL, NULL};
    for (int cycle = 1; cycle <= cycles; cycle++) {
        C c = instantiate("leaks", 1, argv[3], argv[2], &cb, 0, 0);
        if (!c) {
            fprintf(stderr, "cycle %d: fmi2Instantiate returned NULL\n", cycle);
            return 1;
        }
        CHECK(setup(c, 0, 0.0, 0.0, 0, 0.0));
        CHECK(enter(c));
        CHECK(exit_init(c));
        double t = 0.0, out[4];
        unsigned in0 = 0, refs[4] = {0, 1, 2, 3};
        for (int k = 0; k < steps; k++) {
            double f = 1.0 + k;
            CHECK(set_real(c, &in0, 1, &f));
            CHECK(do_step(c, t, h, 1));
            t += h;
            CHECK(get_real(c, refs, 4, out));
            if (k == steps / 2) {
                void *s = NULL, *copy = NULL;
                size_t n = 0;
                CHECK(get_state(c, &s));
                CHECK(state_size(c, s, &n));
                char *bytes = malloc(n);
                CHECK(serialize(c, s, bytes, n));
                CHECK(deserialize(c, bytes, n, &copy));
                free(bytes);
                CHECK(set_state(c, copy));
                CHECK(free_state(c, &copy));
                CHECK(get_state(c, &s)); /* overwrite in place */
                CHECK(free_state(c, &s));
            }
        }
        CHECK(terminate(c));
        free_instance(c);
        if (report > 0 && cycle % report == 0) {
            printf("cycle %d rss_kib %ld\n", cycle, rss_kib());
            fflush(stdout);
        }
    }
    dlclose(lib);
    return errors_logged > 0;
}
