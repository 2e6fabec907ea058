/* bobsim: helpers shared by the command-line commands. */
#include "cli.h"

#include "backend.h"
#include "bob_limits.h"
#include "engine_module.h"
#include "mujoco_backend.h"
#include "model.h"
#include "outfile.h"
#include "run.h"

#include <errno.h>
#include <fcntl.h>
#include <libgen.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

const char *bob_cli_program = "bobsim";

int bob_cli_fail(int status, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "%s: ", bob_cli_program);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return status;
}

int bob_cli_number(const char *text, double lo, double hi, double *out)
{
    double v;
    if (bob_parse_decimal(text, &v) != 0 || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

const struct bob_backend_ops *bob_cli_backend(const char *name, const char *option)
{
    const bob_backend_ops *b = bob_backend_find(name);
    if (!b) {
        bob_cli_fail(2, "%s: unknown backend '%s' (natural, rmatrix, ali3p, ali3p4, ode, mujoco)",
                     option, name);
        return NULL;
    }
    if (b == &bob_backend_mujoco && !bob_mujoco_available()) {
        /* built as a module that does not load, or not built */
        bob_cli_fail(2, "%s: the mujoco backend is not %s: %s", option,
                     bob_engine_is_module(BOB_ENGINE_MUJOCO) ? "usable in this bobsim"
                                                            : "built into this bobsim",
                     bob_mujoco_absent_reason());
        return NULL;
    }
    bob_error err = {{0}};
    if (b == &bob_backend_ode && bob_engine_load(BOB_ENGINE_ODE, &err) != BOB_OK) {
        bob_cli_fail(2, "%s: the ode backend is not usable in this bobsim: %s", option, err.msg);
        return NULL;
    }
    return b;
}

void bob_cli_conditions(const bob_model *m, char *out, size_t size)
{
    size_t n = 0;
    out[0] = 0;
#define ADD(...)                                                                                   \
    do {                                                                                           \
        if (n < size) n += (size_t)snprintf(out + n, size - n, __VA_ARGS__);                       \
    } while (0)
    if (m->ndrivers) {
        double rpm = m->drivers[0].speed * 60 / (2 * M_PI);
        int hold = m->drivers[0].hold;
        if (m->nwheels)
            ADD("legs %s, cadence %.1f rpm", hold ? "fixed" : "moving", rpm);
        else if (hold)
            ADD("driver held, its phase at %.1f rpm", rpm);
        else
            ADD("driver turning at %.1f rpm", rpm);
    }
    if (m->ntorques) ADD("%smean torque %.1f N m", n ? ", " : "", m->torques[0].mean);
    if (m->nwheels || m->grade != 0) ADD("%sgrade %.1f %%", n ? ", " : "", 100 * m->grade);
#undef ADD
}

int bob_cli_data_dir(const char *rel, char *dir, size_t size)
{
    char probe[8400];
    if (access(rel, R_OK) == 0) return snprintf(dir, size, ".") < (int)size ? 0 : -1;
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return -1;
    exe[n] = 0;
    char *slash = strrchr(exe, '/');
    if (!slash) return -1;
    *slash = 0; /* the program's directory */
    static const char *const up[] = {"/../..", "/../share/bobsim", "/.."};
    for (size_t k = 0; k < sizeof up / sizeof up[0]; k++) {
        snprintf(probe, sizeof probe, "%s%s/%s", exe, up[k], rel);
        if (access(probe, R_OK) == 0)
            return snprintf(dir, size, "%s%s", exe, up[k]) < (int)size ? 0 : -1;
    }
    return -1;
}

int bob_cli_integer(const char *text, long lo, long hi, long *out)
{
    const char *p = text;
    if (!p) return -1;
    if (*p == '+' || *p == '-') p++;
    if (!*p) return -1;
    for (; *p; p++)
        if (*p < '0' || *p > '9') return -1;
    double v;
    if (bob_cli_number(text, (double)lo, (double)hi, &v) != 0) return -1;
    *out = (long)v;
    return 0;
}

int bob_cli_number_list(const char *text, double lo, double hi, double *out, int max)
{
    char entry[64];
    int n = 0;
    const char *p = text;
    if (!p || !*p) return -1;
    for (;;) {
        const char *comma = strchr(p, ',');
        size_t len = comma ? (size_t)(comma - p) : strlen(p);
        if (len == 0 || len >= sizeof entry || n == max) return -1;
        memcpy(entry, p, len);
        entry[len] = 0;
        if (bob_cli_number(entry, lo, hi, &out[n]) != 0) return -1;
        n++;
        if (!comma) return n;
        p = comma + 1;
    }
}

int bob_cli_check_outputs(const char *const *outputs, int noutputs, const char *const *inputs,
                          int ninputs)
{
    char why[BOB_MSG_MAX];
    for (int i = 0; i < noutputs; i++) {
        if (!outputs[i]) continue;
        if (bob_outfile_check(outputs[i], inputs, ninputs, why, sizeof why) != 0)
            return bob_cli_fail(BOB_ERR_OUTPUT, "%s", why);
        for (int j = 0; j < i; j++)
            if (outputs[j] && bob_outfile_same(outputs[i], outputs[j]) == 0)
                return bob_cli_fail(BOB_ERR_OUTPUT, "%s: given as two different outputs",
                                    outputs[i]);
    }
    return 0;
}

FILE *bob_cli_create(const char *path, char *tmp, size_t size)
{
    char why[BOB_MSG_MAX];
    if (size < BOB_PATH_MAX) {
        bob_cli_fail(BOB_ERR_OUTPUT, "%s: internal: temporary name buffer too small", path);
        return NULL;
    }
    FILE *f = bob_outfile_create(path, tmp, why, sizeof why);
    if (!f) bob_cli_fail(BOB_ERR_OUTPUT, "%s", why);
    return f;
}

int bob_cli_commit(FILE *f, const char *tmp, const char *path)
{
    char why[BOB_MSG_MAX];
    if (bob_outfile_commit(f, tmp, path, why, sizeof why) != 0)
        return bob_cli_fail(BOB_ERR_OUTPUT, "%s", why);
    return 0;
}

void bob_cli_csv_field(FILE *f, const char *text)
{
    if (!strpbrk(text, ",\"\r\n")) {
        fputs(text, f);
        return;
    }
    fputc('"', f);
    for (const char *p = text; *p; p++) {
        if (*p == '"') fputc('"', f);
        fputc(*p, f);
    }
    fputc('"', f);
}

void bob_cli_csv_fieldf(FILE *f, const char *fmt, ...)
{
    char text[4 * BOB_NAME_MAX + 64];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    bob_cli_csv_field(f, text);
}

int bob_cli_write_interrupted(FILE *f, const char *tmp, const char *path)
{
    if (!bob_cli_signal) return 0;
    bob_outfile_discard(f, tmp);
    return bob_cli_fail(bob_cli_interrupt_status(),
                        "interrupted by signal %d while writing %s: nothing written",
                        (int)bob_cli_signal, path);
}

/* ---- plots ---------------------------------------------------------------------------- */

int bob_plot_open(bob_plot *p, const char *target, int width, int height)
{
    return bob_plot_open_as(p, target, width, height, BOB_PLOT_PNG);
}

int bob_plot_open_as(bob_plot *p, const char *target, int width, int height, bob_plot_format f)
{
    memset(p, 0, sizeof *p);
    p->pid = -1;
    p->target = target;
    char copy[1024], dir[1024];
    snprintf(copy, sizeof copy, "%s", target);
    snprintf(dir, sizeof dir, "%s", dirname(copy));
    if ((size_t)snprintf(p->dir, sizeof p->dir, "%s/.bobsim-plot-XXXXXX", dir) >= sizeof p->dir ||
        !mkdtemp(p->dir))
        return bob_cli_fail(BOB_ERR_OUTPUT, "%s: cannot make a working directory in %s: %s", target,
                            dir, strerror(errno));
    int fds[2];
    if (pipe(fds) != 0) {
        rmdir(p->dir);
        return bob_cli_fail(BOB_ERR_OUTPUT, "%s: cannot run gnuplot: %s", target, strerror(errno));
    }
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) {
        close(fds[0]);
        close(fds[1]);
        rmdir(p->dir);
        return bob_cli_fail(BOB_ERR_OUTPUT, "%s: cannot run gnuplot: %s", target, strerror(errno));
    }
    if (pid == 0) { /* gnuplot, in the private directory, reading the script on stdin */
        dup2(fds[0], 0);
        close(fds[0]);
        close(fds[1]);
        int null = open("/dev/null", O_WRONLY);
        if (null >= 0) {
            dup2(null, 1);
            dup2(null, 2);
        }
        if (chdir(p->dir) != 0) _exit(126);
        execlp("gnuplot", "gnuplot", (char *)NULL);
        _exit(127);
    }
    close(fds[0]);
    p->pid = pid;
    p->old_pipe = signal(SIGPIPE, SIG_IGN); /* gnuplot may exit before reading it all */
    p->gp = fdopen(fds[1], "w");
    if (!p->gp) {
        close(fds[1]);
        bob_plot_close(p);
        return BOB_ERR_OUTPUT;
    }
    static const char *const terminal[] = {"pngcairo size %d,%d noenhanced",
                                           "svg size %d,%d noenhanced background rgb 'white'",
                                           "gif animate delay 8 loop 0 size %d,%d noenhanced"};
    p->svg = f == BOB_PLOT_SVG;
    fprintf(p->gp, "set terminal ");
    fprintf(p->gp, terminal[f], width, height);
    fprintf(p->gp, "\nset output 'plot.png'\n"); /* a fixed name whatever the format */
    return 0;
}

void bob_plot_quote(FILE *gp, const char *text)
{
    fputc('\'', gp);
    for (const unsigned char *c = (const unsigned char *)text; *c; c++) {
        if (*c == '\'')
            fputs("''", gp);
        else if (*c < 0x20 || *c == 0x7f)
            fputc('?', gp);
        else
            fputc(*c, gp);
    }
    fputc('\'', gp);
}

/* gnuplot's SVG terminal escapes '<' and '&' in text but not the '>' of "]]>", which XML
 * forbids in text: each "]]>" of the file becomes "]]&gt;" (its SVG holds no CDATA
 * section). 0, or -1 when the file cannot be read or rewritten. */
static int svg_escape_cdata_end(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    size_t cap = 1 << 16, len = 0;
    char *buf = malloc(cap);
    size_t got;
    while (buf && (got = fread(buf + len, 1, cap - len, f)) > 0) {
        len += got;
        if (len == cap) {
            char *more = realloc(buf, cap *= 2);
            if (!more) {
                free(buf);
                buf = NULL;
            }
            buf = more;
        }
    }
    int bad = !buf || ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return -1;
    }
    int found = 0;
    for (size_t i = 0; i + 2 < len && !found; i++)
        found = buf[i] == ']' && buf[i + 1] == ']' && buf[i + 2] == '>';
    if (!found) {
        free(buf);
        return 0;
    }
    f = fopen(path, "wb");
    if (!f) {
        free(buf);
        return -1;
    }
    for (size_t i = 0; i < len; i++) {
        if (i + 2 < len && buf[i] == ']' && buf[i + 1] == ']' && buf[i + 2] == '>') {
            fputs("]]&gt;", f);
            i += 2;
        } else {
            fputc(buf[i], f);
        }
    }
    free(buf);
    return fclose(f) != 0 ? -1 : 0;
}

int bob_plot_close(bob_plot *p)
{
    int bad = 0;
    if (p->gp) {
        fprintf(p->gp, "unset output\nquit\n");
        bad = ferror(p->gp) != 0;
        bad |= fclose(p->gp) != 0;
        p->gp = NULL;
    }
    int status = -1;
    if (p->pid > 0 && bob_cli_signal) kill(p->pid, SIGTERM); /* its plot is not wanted */
    if (p->pid > 0)
        while (waitpid(p->pid, &status, 0) < 0 && errno == EINTR) {
        }
    signal(SIGPIPE, p->old_pipe ? p->old_pipe : SIG_DFL);
    char png[1100];
    snprintf(png, sizeof png, "%s/plot.png", p->dir);
    struct stat st;
    int rc = 0;
    if (bob_cli_signal) /* interrupted: the plot is not moved onto the target */
        rc = bob_cli_fail(bob_cli_interrupt_status(),
                          "%s: interrupted by signal %d: no plot written", p->target,
                          (int)bob_cli_signal);
    else if (status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 127)
        rc = bob_cli_fail(BOB_ERR_OUTPUT, "%s: gnuplot not found: no plot written", p->target);
    else if (bad || status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0 ||
             lstat(png, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size == 0)
        rc = bob_cli_fail(BOB_ERR_OUTPUT, "%s: gnuplot failed: no plot written", p->target);
    else if (p->svg && svg_escape_cdata_end(png) != 0)
        rc = bob_cli_fail(BOB_ERR_OUTPUT, "%s: cannot finish the SVG: no plot written", p->target);
    else {
        char why[BOB_MSG_MAX];
        if (bob_outfile_rename(png, p->target, why, sizeof why) != 0)
            rc = bob_cli_fail(BOB_ERR_OUTPUT, "%s", why);
    }
    unlink(png);
    rmdir(p->dir);
    return rc;
}

/* ---- interruption ----------------------------------------------------------------------- */

volatile sig_atomic_t bob_cli_signal;

static void on_signal(int sig)
{
    bob_cli_signal = sig;
}

void bob_cli_catch_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

void bob_cli_stop_runs_on_signal(void)
{
    bob_cli_catch_signals();
    bob_set_interrupt_flag(&bob_cli_signal);
}

int bob_cli_interrupt_status(void)
{
    return bob_cli_signal == SIGINT    ? BOB_INTERRUPTED_INT
           : bob_cli_signal == SIGTERM ? BOB_INTERRUPTED_TERM
           : bob_cli_signal            ? 128 + bob_cli_signal
                                       : 0;
}
