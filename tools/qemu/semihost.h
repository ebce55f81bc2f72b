/*
 * semihost.h - ARM semihosting calls the QEMU image needs (prefix qm_sh_).
 *
 * QEMU implements them with -semihosting-config enable=on,target=native;
 * they are the image's only I/O (no UART driver needed).
 */
#ifndef QM_SEMIHOST_H
#define QM_SEMIHOST_H

#include <stddef.h>

/* Print a NUL-terminated string on QEMU's stdout (SYS_WRITE0). */
void qm_sh_write0(const char *s);

/* Copy the -append string into buf (at most n - 1 characters, NUL
 * terminated; SYS_GET_CMDLINE).  Returns 0, or -1 if QEMU refused. */
int qm_sh_cmdline(char *buf, size_t n);

/* Stop QEMU with this exit status (SYS_EXIT_EXTENDED). */
void qm_sh_exit(int status) __attribute__((noreturn));

#endif /* QM_SEMIHOST_H */
