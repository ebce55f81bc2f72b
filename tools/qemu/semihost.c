/*
 * semihost.c - ARM semihosting: operation in r0, argument in r1, trap
 * with `bkpt 0xab` (the Thumb encoding ARMv7-M uses), result in r0.
 */
#include "semihost.h"

#include <stdint.h>

enum {
    SYS_WRITE0 = 0x04,
    SYS_GET_CMDLINE = 0x15,
    SYS_EXIT_EXTENDED = 0x20,
    /* ADP_Stopped_ApplicationExit: the reason code of a normal exit.
     * Plain SYS_EXIT (0x18) on 32-bit ARM takes only the reason in r1
     * and so cannot return a status; the extended call takes a pointer
     * to {reason, status}. */
    ADP_APPLICATION_EXIT = 0x20026
};

static uintptr_t sh_call(uintptr_t op, const void *arg)
{
    /* The call convention pins the registers, hence the register
     * variables. */
    register uintptr_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void qm_sh_write0(const char *s)
{
    (void)sh_call(SYS_WRITE0, s);
}

int qm_sh_cmdline(char *buf, size_t n)
{
    /* {buffer, length}: QEMU writes the string and the length used. */
    struct {
        char *buf;
        uintptr_t len;
    } blk = {buf, n};
    if (n == 0u) {
        return -1;
    }
    buf[0] = '\0';
    if (sh_call(SYS_GET_CMDLINE, &blk) != 0u) {
        return -1;
    }
    buf[blk.len < n ? blk.len : n - 1u] = '\0';
    return 0;
}

void qm_sh_exit(int status)
{
    const uintptr_t blk[2] = {ADP_APPLICATION_EXIT, (uintptr_t)status};
    (void)sh_call(SYS_EXIT_EXTENDED, blk);
    /* Not reached under QEMU; on a debugger without semihosting, park. */
    for (;;) {
        __asm__ volatile("wfi");
    }
}
