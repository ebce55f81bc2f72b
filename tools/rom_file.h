/*
 * rom_file.h - reduced models on disk (host; prefix ct_rom_): the byte
 * image of cm_rom_to_bytes in a file, and the same model as C source of
 * const tables for a firmware's flash (docs/rom.md "File").
 */
#ifndef CT_ROM_FILE_H
#define CT_ROM_FILE_H

#include "crusher.h"
#include "util.h"

/* Write / read a model file: 0, CT_EXIT_FAIL (I/O) or CT_EXIT_USAGE (not
 * a model of this build: one error line naming the reason). */
int ct_rom_write(const ct_io *io, const char *path, const cm_rom_basis *b);
int ct_rom_read(const ct_io *io, const char *path, cm_rom_basis *b);

/* The same read without messages: CM_OK, a cm_rom_from_bytes code, or
 * CT_ROM_UNREADABLE (no such file, or an I/O error). */
#define CT_ROM_UNREADABLE (-301)
int ct_rom_load(const char *path, cm_rom_basis *b);

/* The model as C source: `const cm_rom_basis cm_rom_trained = {...};`. */
int ct_rom_write_c(const ct_io *io, const char *path, const cm_rom_basis *b);

#endif /* CT_ROM_FILE_H */
