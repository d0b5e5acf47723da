//! UART0 on P0.2 (TXD0, mbed USBTX) and P0.3 (RXD0, mbed USBRX) at 921600 baud, 8N1: the
//! board's live output (`mimu_selftest::stream`), read by `mimu record /dev/ttyACM0` (the mbed's
//! interface chip bridges UART0 to USB) or a USB-serial adapter.
//!
//! Baud rate (UM10360 section 14.4.12): PCLK = CCLK = 100 MHz,
//! `baud = PCLK / (16 * DL * (1 + DIVADDVAL / MULVAL))` with DL = 5, DIVADDVAL = 5,
//! MULVAL = 14: 921 053 baud, 0.06 % below 921600 (a UART tolerates about 2 %).
use crate::reg::{self, pincon, sc, uart0};

/// Divisor latch.
const DL: u32 = 5;
/// Fractional divider: DIVADDVAL.
const DIVADDVAL: u32 = 5;
/// Fractional divider: MULVAL.
const MULVAL: u32 = 14;
/// The transmit FIFO holds 16 bytes.
const TX_FIFO: usize = 16;

/// UART0, transmit only.
#[derive(Debug)]
pub struct Uart0(());

impl Uart0 {
    /// Powers, clocks and configures UART0 (921600 baud 8N1, FIFOs on) and its pins.
    pub fn new() -> Self {
        reg::modify(sc::PCONP, 0, 1 << 3);
        reg::modify(sc::PCLKSEL0, 0b11 << 6, 0b01 << 6);
        // P0.2 -> TXD0 (PINSEL0 bits 5:4 = 01), P0.3 -> RXD0 (bits 7:6 = 01).
        reg::modify(pincon::PINSEL0, 0b1111 << 4, 0b0101 << 4);
        reg::write(uart0::LCR, 0x83); // 8 bits, 1 stop, no parity, DLAB = 1
        reg::write(uart0::THR_DLL, DL & 0xFF);
        reg::write(uart0::DLM_IER, DL >> 8);
        reg::write(uart0::FDR, MULVAL << 4 | DIVADDVAL);
        reg::write(uart0::LCR, 0x03); // DLAB = 0
        reg::write(uart0::FCR, 0b111); // FIFOs on, both reset
        Uart0(())
    }

    /// Sends `bytes`: waits for the transmit FIFO to be empty, then fills it with up to 16.
    /// At 921600 baud a frame's output record (84 bytes) takes 0.9 ms, with the raw frame
    /// record 1.8 ms, of busy-waiting.
    pub fn send(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(TX_FIFO) {
            while reg::read(uart0::LSR) & 1 << 5 == 0 {}
            for &b in chunk {
                reg::write(uart0::THR_DLL, b as u32);
            }
        }
    }
}
