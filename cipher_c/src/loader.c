/* loader.c - finds and opens a backend shared library by name or path and
 * checks its table before the dispatcher uses it. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "internal.h"

int valid_name(const char *s)
{
    if (!*s)
        return 0;
    for (; *s; s++)
        if (!((*s >= 'a' && *s <= 'z') || (*s >= 'A' && *s <= 'Z') || (*s >= '0' && *s <= '9') ||
              *s == '_' || *s == '-'))
            return 0;
    return 1;
}

static int check_table(const cipher_backend *be, const char *path, char *err, size_t errlen)
{
    if (!be) {
        write_err(err, errlen, "backend %s: %s() returned NULL", path, CIPHER_BACKEND_SYMBOL);
        return CIPHER_E_BACKEND;
    }
    if (be->abi_version != CIPHER_BACKEND_ABI) {
        write_err(err, errlen, "backend %s: ABI version %d, this library needs %d", path,
                  be->abi_version, CIPHER_BACKEND_ABI);
        return CIPHER_E_BACKEND;
    }
    int blob = be->blob_limbs != NULL;
    const char *missing = !be->name               ? "name"
                          : !be->create           ? "create"
                          : !be->destroy          ? "destroy"
                          : !be->plaintext_modulus ? "plaintext_modulus"
                          : blob                  ? (!be->blob_encrypt ? "blob_encrypt"
                                                     : !be->blob_decrypt ? "blob_decrypt"
                                                     : !be->blob_op      ? "blob_op"
                                                                         : NULL)
                          : !be->modulus          ? "modulus"
                          : !be->encrypt          ? "encrypt"
                          : !be->decrypt          ? "decrypt"
                          : !be->add              ? "add"
                                                  : NULL;
    if (missing) {
        write_err(err, errlen, "backend %s: required member %s is NULL", path, missing);
        return CIPHER_E_BACKEND;
    }
    unsigned caps = be->capabilities;
    if (be->scheme_tag <= 0 || be->scheme_tag > 0xFFFF || be->signed_capacity_bits < 0 ||
        be->signed_capacity_bits > CIPHER_RANDOM_MAX_BITS || !(caps & CIPHER_CAP_ADD) ||
        (blob ? be->encrypt || be->decrypt || be->add || be->sub || be->mul || be->mul_int ||
                    be->signed_capacity_bits != 0 ||
                    !(caps & CIPHER_CAP_MUL_INT) != !be->blob_mul_int
              : !(caps & CIPHER_CAP_SUB) != !be->sub || !(caps & CIPHER_CAP_MUL) != !be->mul ||
                    !(caps & CIPHER_CAP_MUL_INT) != !be->mul_int ||
                    (caps & CIPHER_CAP_APPROXIMATE))) {
        write_err(err, errlen,
                  "backend %s: inconsistent table (scheme tag, capacity, or capabilities "
                  "that do not match the members present)",
                  path);
        return CIPHER_E_BACKEND;
    }
    return CIPHER_OK;
}

static int open_path(const char *path, void **dl, const cipher_backend **be, char *err,
                     size_t errlen)
{
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        const char *why = dlerror();
        write_err(err, errlen, "backend %s: cannot load: %s", path, why ? why : "unknown error");
        return CIPHER_E_BACKEND;
    }
    cipher_backend_entry entry;
    void *sym = dlsym(h, CIPHER_BACKEND_SYMBOL);
    if (!sym) {
        write_err(err, errlen, "backend %s: no symbol %s", path, CIPHER_BACKEND_SYMBOL);
        dlclose(h);
        return CIPHER_E_BACKEND;
    }
    memcpy(&entry, &sym, sizeof entry);
    const cipher_backend *t = entry();
    int rc = check_table(t, path, err, errlen);
    if (rc != CIPHER_OK) {
        dlclose(h);
        return rc;
    }
    *dl = h;
    *be = t;
    return CIPHER_OK;
}

/* Directory holding libcipher.so itself (found through one of its objects),
 * canonical so that messages show a plain path. */
static int self_dir(char *buf, size_t len)
{
    Dl_info info;
    if (!dladdr(&cipher_services_table, &info) || !info.dli_fname)
        return 0;
    char *real = realpath(info.dli_fname, NULL);
    if (!real)
        return 0;
    char *slash = strrchr(real, '/');
    if (slash)
        *(slash == real ? slash + 1 : slash) = '\0';
    int ok = slash && strlen(real) < len;
    if (ok)
        memcpy(buf, real, strlen(real) + 1);
    free(real);
    return ok;
}

static int try_dir(const char *dir, size_t dirlen, const char *name, void **dl,
                   const cipher_backend **be, char *err, size_t errlen, int *found)
{
    char path[4096];
    int w = snprintf(path, sizeof path, "%.*s/libcipher_%s.so", (int)dirlen, dir, name);
    if (w < 0 || (size_t)w >= sizeof path || access(path, F_OK) != 0)
        return CIPHER_E_BACKEND;
    *found = 1;
    return open_path(path, dl, be, err, errlen);
}

/* Whether the canonical path `real` is listed, after canonicalization, in the
 * colon-separated list `list`. */
static int listed(const char *real, const char *list)
{
    for (const char *p = list; p && *p;) {
        const char *colon = strchr(p, ':');
        size_t len = colon ? (size_t)(colon - p) : strlen(p);
        char entry[4096];
        if (len > 0 && len < sizeof entry && p[0] == '/') {
            memcpy(entry, p, len);
            entry[len] = '\0';
            char *canon = realpath(entry, NULL);
            int same = canon && strcmp(canon, real) == 0;
            free(canon);
            if (same)
                return 1;
        }
        p = colon ? colon + 1 : p + len;
    }
    return 0;
}

/* Whether `real` is a libcipher_<name>.so in the directory of the binary holding
 * `caller`: an FMU resolves a bare name to the backend shipped beside it, even when the
 * process loaded another libcipher.so first. */
static int beside_caller(const char *real, const void *caller)
{
    Dl_info info;
    if (!caller || !dladdr(caller, &info) || !info.dli_fname)
        return 0;
    char *dir = realpath(info.dli_fname, NULL);
    if (!dir)
        return 0;
    char *slash = strrchr(dir, '/');
    const char *base = strrchr(real, '/') + 1;
    size_t dirlen = slash ? (size_t)(slash - dir) : 0;
    size_t blen = strlen(base);
    int ok = slash && (size_t)(base - 1 - real) == dirlen && strncmp(real, dir, dirlen) == 0 &&
             strncmp(base, "libcipher_", 10) == 0 && blen > 13 && strcmp(base + blen - 3, ".so") == 0;
    free(dir);
    return ok;
}

/* A backend given by path is native code that the caller's data may have named: it is
 * loaded only from libcipher.so's own directory (the bundled backends), as a
 * libcipher_<name>.so beside the calling binary, or when the user listed it in
 * ENCDYN_ALLOW_BACKENDS. A relative path is refused rather than resolved against
 * whatever the current directory is. */
static int path_allowed(const char *spec, const char *self, int have_self, const void *caller,
                        char *err, size_t errlen)
{
    if (spec[0] != '/') {
        write_err(err, errlen, "backend %s: a relative path is not resolved against the current "
                  "directory (give a backend name, or an absolute path)", spec);
        return 0;
    }
    char *real = realpath(spec, NULL);
    if (!real) {
        write_err(err, errlen, "backend %s: no such file", spec);
        return 0;
    }
    char *slash = strrchr(real, '/');
    size_t dirlen = slash == real ? 1 : (size_t)(slash - real);
    int ok = (have_self && strlen(self) == dirlen && strncmp(real, self, dirlen) == 0) ||
             beside_caller(real, caller) || listed(real, getenv("ENCDYN_ALLOW_BACKENDS"));
    if (!ok)
        write_err(err, errlen, "backend %s: not allowed: a library outside %s is loaded by path "
                  "only when ENCDYN_ALLOW_BACKENDS lists it", spec, have_self ? self : "(unknown)");
    free(real);
    return ok;
}

int open_backend(const char *spec, const void *caller, void **dl, const cipher_backend **be,
                 char *err, size_t errlen)
{
    char self[4096] = "(unknown)";
    int have_self = self_dir(self, sizeof self);
    if (strchr(spec, '/')) {
        if (!path_allowed(spec, self, have_self, caller, err, errlen))
            return CIPHER_E_BACKEND;
        return open_path(spec, dl, be, err, errlen);
    }
    if (!valid_name(spec)) {
        write_err(err, errlen,
                  "backend '%s': a name must be letters, digits, '_' or '-' (or give a path)",
                  spec);
        return CIPHER_E_BACKEND;
    }
    int found = 0;
    if (have_self) {
        int rc = try_dir(self, strlen(self), spec, dl, be, err, errlen, &found);
        if (found)
            return rc;
    }
    const char *env = getenv("ENCDYN_CIPHER_PATH");
    for (const char *p = env; p && *p;) {
        const char *colon = strchr(p, ':');
        size_t len = colon ? (size_t)(colon - p) : strlen(p);
        if (len > 0) {
            int rc = try_dir(p, len, spec, dl, be, err, errlen, &found);
            if (found)
                return rc;
        }
        p = colon ? colon + 1 : p + len;
    }
    write_err(err, errlen, "backend '%s': libcipher_%s.so not found in %s nor in "
              "ENCDYN_CIPHER_PATH=%s", spec, spec, self, env ? env : "(unset)");
    return CIPHER_E_BACKEND;
}
