/* QEMU `-M malta` (MIPS 4KEc, 128 MiB RAM at physical 0): the image runs in KSEG0 (cached,
   unmapped) above QEMU's boot code and environment block. Stack: 64 KiB after .bss. */
ENTRY(_start)
SECTIONS
{
  . = 0x80100000;
  .text : { KEEP(*(.text.start)) *(.text .text.*) }
  .rodata : { *(.rodata .rodata.*) }
  .data : { *(.data .data.*) _gp = ALIGN(16) + 0x7ff0; *(.sdata .sdata.*) }
  .bss (NOLOAD) : { *(.sbss .sbss.*) *(.bss .bss.*) *(COMMON) }
  . = ALIGN(16);
  . = . + 0x10000;
  __stack_top = .;
}
