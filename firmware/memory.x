/* The memory of the Arm MPS2 FPGA images AN386 (Cortex-M4F) and AN500 (Cortex-M7) as QEMU models
   them: ZBT SSRAM1 (4 MiB at 0x0000_0000) holds the vector table, the code and the constants, as
   a microcontroller's flash would; ZBT SSRAM2&3 (4 MiB at 0x2000_0000) holds .data, .bss and the
   stack (cortex-m-rt puts the stack at the top of RAM, growing down).
   On your own part, put its flash and SRAM here (e.g. STM32F407: FLASH 0x08000000 1M,
   RAM 0x20000000 128K). The firmware needs well under 64 KiB of flash and 16 KiB of RAM:
   see README.md for the measured figures. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
