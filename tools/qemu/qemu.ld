/*
 * qemu.ld - memory map of the QEMU MPS2 boards the instruction counts run
 * on (mps2-an500: Cortex-M7, mps2-an386: Cortex-M4): 4 MB of code memory at
 * 0x00000000, where the core fetches the vector table at reset, and 4 MB of
 * RAM at 0x20000000 for .data, .bss, newlib's heap and the stack.
 */
MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(qm_reset)

/* Room kept below the top of RAM for the stack: the tick path needs
 * about 6 KB (docs/firmware.md), printf a few hundred bytes more.  The
 * loaded-model image (Makefile QEMU_ROMONLY) links with a smaller stack
 * and a RAM budget (--defsym): .data, .bss and the stack must fit it. */
__stack_size = DEFINED(__stack_size) ? __stack_size : 64K;
__ram_budget = DEFINED(__ram_budget) ? __ram_budget : 4M;

SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > CODE

    .text : {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > CODE

    /* newlib's libm and libc objects carry unwind tables */
    .ARM.exidx : {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > CODE
    __text_end = .;

    /* Initialised data: linked in RAM, stored after the code, copied by
     * the reset handler. */
    .data : {
        . = ALIGN(4);
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > CODE
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : {
        . = ALIGN(4);
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(8);
        __bss_end = .;
    } > RAM

    /* newlib's _sbrk (nosys) grows the heap from `end` (printf's float
     * conversion allocates); the stack grows down from the top. */
    end = __bss_end;
    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    __stack_limit = __stack_top - __stack_size;
    ASSERT(__bss_end + __stack_size <= __stack_top,
           "the model does not fit the 4 MB of RAM: lower QEMU_NX/QEMU_NY")
    ASSERT(__bss_end - ORIGIN(RAM) + __stack_size <= __ram_budget,
           "the image's .data, .bss and stack do not fit its RAM budget")
}
