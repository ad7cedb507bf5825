//! The board's link to the host, over Arm semihosting (QEMU `-semihosting-config
//! enable=on,target=native`): the command line, files on the host, stderr and the exit status.
//! On a real board this module is what changes: the samples come from the ADCs at each timer
//! interrupt and the commands go to the GPIO pins (see README.md).

use cortex_m_semihosting::{debug, nr, syscall1};

/// A host file open for reading or writing.
pub struct File {
    handle: usize,
}

/// The host refused an operation on a file.
#[derive(Clone, Copy, Debug)]
pub struct IoError;

impl File {
    fn open_mode(path: &str, mode: usize) -> Result<File, IoError> {
        // SYS_OPEN takes a NUL-terminated name and its length without the NUL.
        let mut name = [0u8; 512];
        if path.len() >= name.len() {
            return Err(IoError);
        }
        name[..path.len()].copy_from_slice(path.as_bytes());
        let block = [name.as_ptr() as usize, mode, path.len()];
        // Safety: the block points at live memory for the duration of the call.
        let handle = unsafe { syscall1(nr::OPEN, block.as_ptr() as usize) };
        if handle as isize == -1 {
            Err(IoError)
        } else {
            Ok(File { handle })
        }
    }

    /// Opens `path` on the host for reading (binary).
    pub fn open(path: &str) -> Result<File, IoError> {
        File::open_mode(path, nr::open::R_BINARY)
    }

    /// Creates (or truncates) `path` on the host for writing (binary).
    pub fn create(path: &str) -> Result<File, IoError> {
        File::open_mode(path, nr::open::W_TRUNC_BINARY)
    }

    /// The host's standard error stream.
    pub fn stderr() -> Result<File, IoError> {
        File::open_mode(":tt", nr::open::W_APPEND)
    }

    /// Reads up to `buf.len()` bytes; `Ok(0)` at the end of the file.
    pub fn read(&mut self, buf: &mut [u8]) -> Result<usize, IoError> {
        let block = [self.handle, buf.as_mut_ptr() as usize, buf.len()];
        // Safety: the host writes at most buf.len() bytes into buf.
        let not_read = unsafe { syscall1(nr::READ, block.as_ptr() as usize) };
        if not_read > buf.len() {
            return Err(IoError);
        }
        Ok(buf.len() - not_read)
    }

    /// Writes all of `bytes`.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), IoError> {
        if bytes.is_empty() {
            return Ok(());
        }
        let block = [self.handle, bytes.as_ptr() as usize, bytes.len()];
        // Safety: the host only reads bytes.len() bytes from bytes.
        let not_written = unsafe { syscall1(nr::WRITE, block.as_ptr() as usize) };
        if not_written == 0 {
            Ok(())
        } else {
            Err(IoError)
        }
    }
}

impl Drop for File {
    fn drop(&mut self) {
        let block = [self.handle];
        // Safety: the handle came from SYS_OPEN and is closed once.
        unsafe { syscall1(nr::CLOSE, block.as_ptr() as usize) };
    }
}

/// The program's command line (QEMU's `-semihosting-config ...,arg=A,arg=B`, joined by
/// spaces), copied into `buf`; `None` if the host gives none or it does not fit.
pub fn command_line(buf: &mut [u8]) -> Option<&str> {
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // Safety: the host writes at most buf.len() bytes into buf and the length into block[1].
    let status = unsafe { syscall1(nr::GET_CMDLINE, block.as_mut_ptr() as usize) };
    // The host wrote block[1] behind the compiler's back.
    let len = unsafe { core::ptr::read_volatile(&block[1]) };
    if status != 0 || len > buf.len() {
        return None;
    }
    core::str::from_utf8(&buf[..len]).ok()
}

/// Ends the program: QEMU exits with status 0 (`ok`) or 1.
pub fn exit(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    // Not reached under a semihosting host; on a bare board without one, stop here.
    loop {
        cortex_m::asm::wfi();
    }
}

/// A buffered writer to a host [`File`]: one semihosting call per 4 KiB.
pub struct Writer {
    file: File,
    buf: [u8; 4096],
    len: usize,
}

impl Writer {
    /// Buffers writes to `file`.
    pub fn new(file: File) -> Writer {
        Writer {
            file,
            buf: [0; 4096],
            len: 0,
        }
    }

    /// Appends `bytes`.
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), IoError> {
        if self.len + bytes.len() > self.buf.len() {
            self.flush()?;
        }
        if bytes.len() > self.buf.len() {
            return self.file.write_all(bytes);
        }
        self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
        Ok(())
    }

    /// Writes out what is buffered.
    pub fn flush(&mut self) -> Result<(), IoError> {
        let n = self.len;
        self.len = 0;
        self.file.write_all(&self.buf[..n])
    }
}
