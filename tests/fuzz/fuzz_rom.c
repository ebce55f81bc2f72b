/*
 * fuzz_rom.c - libFuzzer harness: the reduced model's loader
 * (cm_rom_from_bytes, which `crusher run --rom` and a firmware use on a
 * model file), `make fuzz`, at the firmware's capacities.
 *
 * Each input is loaded twice: as it is, and with its last 4 bytes set to
 * the FNV-1a checksum of the rest, so that a mutation reaches the
 * loader's structural checks and cm_rom_check instead of stopping at the
 * checksum.  The model seeds are longer than the other harnesses' inputs:
 * `make fuzz` runs this one with -max_len=16384, so that the seeds load
 * whole.
 *
 * Oracles besides the sanitizers: an accepted image passes cm_rom_check
 * and writes back to the same bytes (cm_rom_to_bytes), and a refused one
 * is refused with one of the loader's codes.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "crusher.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static cm_rom_basis g_b;
static unsigned char g_out[1 << 20];
static unsigned char g_in[1 << 20];

static void fail(const char *what, long a)
{
    (void)fprintf(stderr, "fuzz_rom: %s (%ld)\n", what, a);
    abort();
}

/* The loader's checksum (rom_io.c, restated: the harness is its oracle). */
static unsigned fnv1a(const unsigned char *p, size_t n)
{
    unsigned h = 2166136261u;
    for (size_t k = 0; k < n; k++)
        h = (h ^ p[k]) * 16777619u;
    return h;
}

static void load(const uint8_t *data, size_t size)
{
    const int rc = cm_rom_from_bytes(data, (long)size, &g_b);
    if (rc != CM_OK) {
        if (rc != CM_ERR_ROM_FORMAT && rc != CM_ERR_ROM_VERSION &&
            rc != CM_ERR_ROM_CHECKSUM && rc != CM_ERR_ROM_CONFIG)
            fail("unexpected code", rc);
        return;
    }
    if (cm_rom_check(&g_b) != CM_OK)
        fail("accepted image fails cm_rom_check", 0);
    const long n = cm_rom_to_bytes(&g_b, g_out, (long)sizeof g_out);
    if (n != (long)size || memcmp(g_out, data, size) != 0)
        fail("accepted image does not write back to its bytes", n);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    load(data, size);
    if (size >= 4 && size <= sizeof g_in) {
        memcpy(g_in, data, size);
        const unsigned h = fnv1a(g_in, size - 4);
        for (int k = 0; k < 4; k++) /* little-endian, as the file */
            g_in[size - 4 + (size_t)k] = (unsigned char)(h >> (8 * k));
        load(g_in, size);
    }
    return 0;
}
