//! The few LPC1768 registers this firmware uses, written by hand (UM10360, LPC176x/5x user
//! manual, rev. 4.1). There is no maintained register crate for the LPC17xx.
//! Offsets are written `BASE + 0x00` on purpose, to read like the manual's tables.
#![allow(clippy::identity_op)]

/// System control block.
pub mod sc {
    const BASE: usize = 0x400F_C000;
    /// Flash accelerator configuration (FLASHTIM in bits 15:12).
    pub const FLASHCFG: usize = BASE + 0x000;
    /// PLL0 control: bit 0 enable, bit 1 connect.
    pub const PLL0CON: usize = BASE + 0x080;
    /// PLL0 configuration: MSEL0 (M - 1) in bits 14:0, NSEL0 (N - 1) in bits 23:16.
    pub const PLL0CFG: usize = BASE + 0x084;
    /// PLL0 status: bit 24 enabled, bit 25 connected, bit 26 locked.
    pub const PLL0STAT: usize = BASE + 0x088;
    /// PLL0 feed: 0xAA then 0x55 makes PLL0CON/PLL0CFG changes take effect.
    pub const PLL0FEED: usize = BASE + 0x08C;
    /// Peripheral power: bit 3 UART0, bit 21 SSP0.
    pub const PCONP: usize = BASE + 0x0C4;
    /// Peripheral clock selection 0: PCLK_UART0 in bits 7:6 (01 = CCLK).
    pub const PCLKSEL0: usize = BASE + 0x1A8;
    /// CPU clock divider: CCLK = PLL0 output / (CCLKSEL + 1).
    pub const CCLKCFG: usize = BASE + 0x104;
    /// PLL0 clock source: 1 = main oscillator.
    pub const CLKSRCSEL: usize = BASE + 0x10C;
    /// System controls and status: bit 5 OSCEN, bit 6 OSCSTAT.
    pub const SCS: usize = BASE + 0x1A0;
}

/// Pin connect block.
pub mod pincon {
    const BASE: usize = 0x4002_C000;
    /// Functions of P0.0..15 (2 bits each).
    pub const PINSEL0: usize = BASE + 0x00;
    /// Functions of P0.16..31.
    pub const PINSEL1: usize = BASE + 0x04;
    /// Functions of P2.0..15.
    pub const PINSEL4: usize = BASE + 0x10;
    /// Open-drain mode of port 2 pins (1 bit each).
    pub const PINMODE_OD2: usize = BASE + 0x70;
}

/// Fast GPIO (AHB), port 0 and port 2.
pub mod gpio {
    /// Port 0 base.
    pub const P0: usize = 0x2009_C000;
    /// Port 2 base.
    pub const P2: usize = 0x2009_C040;
    /// Direction (1 = output), offset from a port base.
    pub const DIR: usize = 0x00;
    /// Mask (1 = pin ignored by PIN writes and reads as 0).
    pub const MASK: usize = 0x10;
    /// Pin levels (read) / output levels of unmasked pins (write).
    pub const PIN: usize = 0x14;
    /// Write 1s to set outputs high.
    pub const SET: usize = 0x18;
    /// Write 1s to set outputs low.
    pub const CLR: usize = 0x1C;
}

/// SSP0 (SPI master for the SD card).
pub mod ssp0 {
    const BASE: usize = 0x4008_8000;
    /// Control 0: DSS (bits 3:0, 7 = 8 bits), FRF, CPOL, CPHA, SCR (bits 15:8).
    pub const CR0: usize = BASE + 0x00;
    /// Control 1: bit 1 SSE (enable), bit 2 MS (0 = master).
    pub const CR1: usize = BASE + 0x04;
    /// Data.
    pub const DR: usize = BASE + 0x08;
    /// Status: bit 1 TNF (transmit not full), bit 2 RNE (receive not empty), bit 4 BSY.
    pub const SR: usize = BASE + 0x0C;
    /// Clock prescaler (even, 2..=254): SCK = PCLK / (CPSR * (SCR + 1)).
    pub const CPSR: usize = BASE + 0x10;
}

/// UART0 (16C550-like, UM10360 chapter 14).
pub mod uart0 {
    const BASE: usize = 0x4000_C000;
    /// Transmit holding register (write, DLAB = 0) / divisor latch LSB (DLAB = 1).
    pub const THR_DLL: usize = BASE + 0x00;
    /// Divisor latch MSB (DLAB = 1) / interrupt enable (DLAB = 0).
    pub const DLM_IER: usize = BASE + 0x04;
    /// FIFO control (write): bit 0 enable, bits 1-2 reset RX/TX FIFOs.
    pub const FCR: usize = BASE + 0x08;
    /// Line control: bits 1:0 word length (11 = 8 bits), bit 7 DLAB.
    pub const LCR: usize = BASE + 0x0C;
    /// Line status: bit 5 THRE (transmit FIFO empty).
    pub const LSR: usize = BASE + 0x14;
    /// Fractional divider: DIVADDVAL in bits 3:0, MULVAL in bits 7:4.
    pub const FDR: usize = BASE + 0x28;
}

/// SysTick (Cortex-M3 core).
pub mod systick {
    /// Control and status: bit 0 ENABLE, bit 1 TICKINT, bit 2 CLKSOURCE (1 = CPU), bit 16 COUNTFLAG.
    pub const CSR: usize = 0xE000_E010;
    /// Reload value (24 bits).
    pub const RVR: usize = 0xE000_E014;
    /// Current value (write clears).
    pub const CVR: usize = 0xE000_E018;
}

/// Writes a 32-bit peripheral register.
#[inline(always)]
pub fn write(addr: usize, value: u32) {
    // SAFETY: every address passed here is one of the constants above: a memory-mapped,
    // 32-bit, word-aligned LPC1768 or Cortex-M3 register that is always accessible. Volatile,
    // so the access happens exactly once and in program order.
    unsafe { core::ptr::write_volatile(addr as *mut u32, value) }
}

/// Reads a 32-bit peripheral register.
#[inline(always)]
pub fn read(addr: usize) -> u32 {
    // SAFETY: as for `write`.
    unsafe { core::ptr::read_volatile(addr as *const u32) }
}

/// Read-modify-write: clears `clear`, then sets `set`.
#[inline(always)]
pub fn modify(addr: usize, clear: u32, set: u32) {
    write(addr, (read(addr) & !clear) | set);
}
