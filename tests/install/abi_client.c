/*
 * abi_client.c - the ABI tests' client (tests/install/run.sh).  run.sh
 * builds it with a configuration other than the library's:
 *   - as is: the link must fail on the configuration's symbol;
 *   - with -DFORGE: it defines that symbol itself to get past the linker,
 *     and cm_model_init must then refuse with CM_ERR_ABI and write nothing.
 * Built with the library's own configuration it links, and init succeeds.
 */
#include <stdio.h>
#include <string.h>

#include "crusher.h"

#ifdef FORGE
const cm_abi CM_ABI_SYMBOL = {CM_ABI_VERSION, (unsigned)sizeof(real_t),
                              CM_MAX_NX, CM_MAX_NY, CM_1D_MAX_N,
                              (unsigned long)sizeof(cm_model), 0, 0, 0};
#endif

static cm_model model;

int main(void)
{
    cm_model_params prm;
    cm_model_default_params(&prm);
    prm.flow.nx = 8;
    prm.flow.ny = 2;
    memset(&model, 0x5a, sizeof model);
    int rc = cm_model_init(&model, &prm, (real_t)0.7);
    size_t touched = 0;
    for (size_t i = 0; i < sizeof model; i++) {
        touched += ((const unsigned char *)&model)[i] != 0x5a;
    }
    (void)printf("abi_client: cm_model_init: %s (%zu bytes written)\n",
                 cm_strerror(rc), touched);
#ifdef FORGE
    return rc == CM_ERR_ABI && touched == 0 ? 0 : 1;
#else
    return rc == CM_OK ? 0 : 1;
#endif
}
