/*
 * fuzz_rom.c - libFuzzer harness: the reduced model's loader
 * (cm_rom_from_bytes, which `crusher run --rom` and a firmware use on a
 * model file), `make fuzz`, at the firmware's capacities.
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

static void fail(const char *what, long a)
{
    (void)fprintf(stderr, "fuzz_rom: %s (%ld)\n", what, a);
    abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const int rc = cm_rom_from_bytes(data, (long)size, &g_b);
    if (rc != CM_OK) {
        if (rc != CM_ERR_ROM_FORMAT && rc != CM_ERR_ROM_VERSION &&
            rc != CM_ERR_ROM_CHECKSUM && rc != CM_ERR_ROM_CONFIG)
            fail("unexpected code", rc);
        return 0;
    }
    if (cm_rom_check(&g_b) != CM_OK)
        fail("accepted image fails cm_rom_check", 0);
    const long n = cm_rom_to_bytes(&g_b, g_out, (long)sizeof g_out);
    if (n != (long)size || memcmp(g_out, data, size) != 0)
        fail("accepted image does not write back to its bytes", n);
    return 0;
}
