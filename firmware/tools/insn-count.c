/*
 * insn-count: a QEMU TCG plugin that counts executed guest instructions.
 *
 *   gcc -shared -fPIC -O2 -o libinsn.so insn-count.c      (scripts/qemu-setup)
 *   qemu-system-arm ... -plugin libinsn.so,out=FILE -d plugin
 *
 * At exit it writes the total as one decimal number and a newline to FILE,
 * or prints "insns: N" to stderr when no out= is given.
 *
 * Debian's QEMU 7.2 supports plugins but ships no qemu-plugin.h, so the few
 * declarations used are written out below. They follow QEMU 7.2's
 * include/qemu/qemu-plugin.h (plugin API version 1); the functions are
 * resolved against the QEMU binary when it dlopen()s this library.
 */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))

typedef uint64_t qemu_plugin_id_t;

/* Only passed to us; the layout matters just so the pointer type is right. */
typedef struct qemu_info_t {
    const char *target_name;
    struct { int min; int cur; } version;
    bool system_emulation;
    union { struct { int smp_vcpus; int max_vcpus; } system; };
} qemu_info_t;

struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };

typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id,
                                               struct qemu_plugin_tb *tb);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id,
                                           qemu_plugin_vcpu_tb_trans_cb_t cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb,
                                                 size_t idx);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn,
                                                enum qemu_plugin_op op,
                                                void *ptr, uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id,
                                    qemu_plugin_udata_cb_t cb, void *userdata);

/* QEMU refuses a plugin that does not say which API it was written for. */
QEMU_PLUGIN_EXPORT int qemu_plugin_version = 1;

/* One counter is exact only for one vCPU (inline adds are not atomic);
 * the Cortex-M boards have one. */
static uint64_t insn_count;
static const char *out_path;

static void tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    /* An add before each instruction rather than one per block: a block
     * left early (an exception, a semihosting exit) then counts only the
     * instructions that really ran. */
    size_t n = qemu_plugin_tb_n_insns(tb);
    for (size_t i = 0; i < n; i++)
        qemu_plugin_register_vcpu_insn_exec_inline(
            qemu_plugin_tb_get_insn(tb, i), QEMU_PLUGIN_INLINE_ADD_U64,
            &insn_count, 1);
}

static void at_exit(qemu_plugin_id_t id, void *userdata)
{
    if (!out_path) {
        fprintf(stderr, "insns: %" PRIu64 "\n", insn_count);
        return;
    }
    FILE *f = fopen(out_path, "w");
    if (!f || fprintf(f, "%" PRIu64 "\n", insn_count) < 0 || fclose(f) != 0)
        perror(out_path); /* QEMU is already exiting: all we can do is say so */
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id,
                                           const qemu_info_t *info,
                                           int argc, char **argv)
{
    for (int i = 0; i < argc; i++) {
        if (strncmp(argv[i], "out=", 4) == 0) {
            out_path = argv[i] + 4; /* argv lives as long as the plugin */
        } else {
            fprintf(stderr, "insn-count: unknown argument '%s'\n", argv[i]);
            return -1;
        }
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, tb_trans);
    qemu_plugin_register_atexit_cb(id, at_exit, NULL);
    return 0;
}
