/* STM32F411RE (NUCLEO-F411RE): 512 KiB flash, 128 KiB SRAM.
   Also used for the Cortex-M4F replay under QEMU `-M netduinoplus2` (STM32F405: 1 MiB flash at
   the same address, 128 KiB SRAM at the same address), so the replay runs the board's memory map. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
