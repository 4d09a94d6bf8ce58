/*
 * insn_count: a QEMU TCG plugin that counts executed guest instructions between two marker
 * addresses.
 *
 * Arguments (-plugin libinsn_count.so,start=ADDR,stop=ADDR[,out=FILE][,intervals=FILE]):
 *   start, stop  addresses (hex 0x... or decimal) of the first instruction of the firmware's
 *                marker functions (attitude_bench_start / attitude_bench_stop, Thumb bit cleared).
 *   out          file for the summary (default: stderr).
 *   intervals    optional file receiving one line per interval: its instruction count.
 *   profile      optional file receiving, for every TB executed inside intervals (the first
 *                excluded), `0xADDR COUNT`: its start address and the instructions it executed
 *                there in total (map addresses to functions/lines with llvm-symbolizer).
 *
 * An interval begins when the translation block (TB) starting at `start` executes, and ends when
 * the TB starting at `stop` executes; it counts every instruction of every TB executed in between,
 * including the marker body of `start` and the call of `stop` (that fixed overhead is what the
 * first, empty, interval measures: the firmware runs one empty pair before its loop). Counting is
 * per TB: both markers are separate functions, so they start TBs of their own, and the counted
 * code raises no exceptions, so every TB that starts also runs to its end.
 *
 * The summary line: total=<all guest instructions> intervals=<n, excluding the first>
 * overhead=<first interval> sum=<sum of the others> min=<> max=<> mean=<sum/n> net_mean=<mean -
 * overhead>.
 *
 * Builds against the qemu-plugin.h of the QEMU that loads it (API version 1, QEMU 7.2):
 *   gcc -O2 -shared -fPIC -fvisibility=hidden -I<include> -o libinsn_count.so insn_count.c
 */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <qemu-plugin.h>

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

enum { FLAG_START = 1, FLAG_STOP = 2 };

static uint64_t start_addr = UINT64_MAX, stop_addr = UINT64_MAX;
static uint64_t total;          /* all executed instructions */
static uint64_t current;        /* instructions in the open interval */
static int active;
static uint64_t n_intervals;    /* closed intervals, the first included */
static uint64_t first, sum, min_c = UINT64_MAX, max_c;
static char *out_path, *intervals_path, *profile_path;
static FILE *intervals_file;

/* Profile: open addressing hash table of TB start address -> instructions executed. */
#define PROFILE_SLOTS (1u << 16)
static uint64_t prof_addr[PROFILE_SLOTS], prof_count[PROFILE_SLOTS];

static void profile_add(uint64_t addr, uint64_t n)
{
    uint32_t h = (uint32_t)((addr * 0x9E3779B97F4A7C15ull) >> 48) & (PROFILE_SLOTS - 1);
    for (uint32_t i = 0; i < PROFILE_SLOTS; i++, h = (h + 1) & (PROFILE_SLOTS - 1)) {
        if (prof_count[h] == 0 || prof_addr[h] == addr) {
            prof_addr[h] = addr;
            prof_count[h] += n;
            return;
        }
    }
}

struct tb_info {
    uint64_t vaddr;
    uint64_t n;
    int flags;
};

static void tb_exec(unsigned int vcpu_index, void *udata)
{
    const struct tb_info *tb = udata;
    uint64_t n = tb->n;
    int v = tb->flags;
    (void)vcpu_index;
    if ((v & FLAG_STOP) && active) {
        active = 0;
        if (n_intervals == 0) {
            first = current;
        } else {
            sum += current;
            if (current < min_c) {
                min_c = current;
            }
            if (current > max_c) {
                max_c = current;
            }
        }
        if (intervals_file) {
            fprintf(intervals_file, "%" PRIu64 "\n", current);
        }
        n_intervals++;
    }
    if (v & FLAG_START) {
        active = 1;
        current = 0;
    }
    total += n;
    if (active) {
        current += n;
        if (profile_path && n_intervals > 0) {
            profile_add(tb->vaddr, n);
        }
    }
}

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    /* One record per translation, never freed: TBs are few (a firmware image), and QEMU may
     * still run a TB after a flush of the cache. */
    struct tb_info *info = malloc(sizeof *info);
    (void)id;
    if (!info) {
        abort();
    }
    info->vaddr = qemu_plugin_tb_vaddr(tb);
    info->n = qemu_plugin_tb_n_insns(tb);
    info->flags = (info->vaddr == start_addr ? FLAG_START : 0) |
                  (info->vaddr == stop_addr ? FLAG_STOP : 0);
    qemu_plugin_register_vcpu_tb_exec_cb(tb, tb_exec, QEMU_PLUGIN_CB_NO_REGS, info);
}

static void at_exit(qemu_plugin_id_t id, void *p)
{
    FILE *f = stderr;
    uint64_t n = n_intervals > 0 ? n_intervals - 1 : 0;
    (void)id;
    (void)p;
    if (intervals_file) {
        fclose(intervals_file);
    }
    if (out_path) {
        f = fopen(out_path, "w");
        if (!f) {
            f = stderr;
        }
    }
    if (n == 0) {
        min_c = 0;
    }
    fprintf(f,
            "total=%" PRIu64 " intervals=%" PRIu64 " overhead=%" PRIu64 " sum=%" PRIu64
            " min=%" PRIu64 " max=%" PRIu64 " mean=%.3f net_mean=%.3f\n",
            total, n, first, sum, min_c, max_c, n ? (double)sum / (double)n : 0.0,
            n ? (double)sum / (double)n - (double)first : 0.0);
    if (f != stderr) {
        fclose(f);
    }
    if (profile_path) {
        FILE *pf = fopen(profile_path, "w");
        if (pf) {
            for (uint32_t i = 0; i < PROFILE_SLOTS; i++) {
                if (prof_count[i]) {
                    fprintf(pf, "0x%" PRIx64 " %" PRIu64 "\n", prof_addr[i], prof_count[i]);
                }
            }
            fclose(pf);
        }
    }
}

static int parse_addr(const char *s, uint64_t *v)
{
    char *end;
    *v = strtoull(s, &end, 0);
    return *s != '\0' && *end == '\0';
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc,
                                           char **argv)
{
    (void)info;
    for (int i = 0; i < argc; i++) {
        char *eq = strchr(argv[i], '=');
        if (!eq) {
            fprintf(stderr, "insn_count: bad argument '%s'\n", argv[i]);
            return -1;
        }
        *eq = '\0';
        const char *k = argv[i], *v = eq + 1;
        if (strcmp(k, "start") == 0 && parse_addr(v, &start_addr)) {
            start_addr &= ~(uint64_t)1; /* Thumb bit */
        } else if (strcmp(k, "stop") == 0 && parse_addr(v, &stop_addr)) {
            stop_addr &= ~(uint64_t)1;
        } else if (strcmp(k, "out") == 0) {
            out_path = strdup(v);
        } else if (strcmp(k, "profile") == 0) {
            profile_path = strdup(v);
        } else if (strcmp(k, "intervals") == 0) {
            intervals_path = strdup(v);
        } else {
            fprintf(stderr, "insn_count: bad argument '%s=%s'\n", k, v);
            return -1;
        }
    }
    if (intervals_path) {
        intervals_file = fopen(intervals_path, "w");
        if (!intervals_file) {
            fprintf(stderr, "insn_count: cannot write '%s'\n", intervals_path);
            return -1;
        }
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
    qemu_plugin_register_atexit_cb(id, at_exit, NULL);
    return 0;
}
