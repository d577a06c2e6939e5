//! SIGINT and SIGTERM: blocked in every thread and taken by one of the command's own, which
//! removes the temporaries being written (`output::remove_temporaries`) and exits with 128 plus
//! the signal's number, as a shell reports a killed command. A SIGKILL cannot be caught; the
//! next write to the same path sweeps up what it left.

/// Call before any other thread starts: threads inherit the blocked signals.
pub(crate) fn install() {
    #[cfg(unix)]
    unix::install();
}

#[cfg(unix)]
mod unix {
    pub(super) fn install() {
        let mut set = std::mem::MaybeUninit::<libc::sigset_t>::uninit();
        // SAFETY: libc's signal-set functions have no safe wrapper. `sigemptyset` initialises
        // the set it is given, so `assume_init` follows it; `sigaddset` and `pthread_sigmask`
        // read that initialised set, and a null old-set pointer is allowed.
        let set = unsafe {
            libc::sigemptyset(set.as_mut_ptr());
            libc::sigaddset(set.as_mut_ptr(), libc::SIGINT);
            libc::sigaddset(set.as_mut_ptr(), libc::SIGTERM);
            let set = set.assume_init();
            if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
                return;
            }
            set
        };
        std::thread::spawn(move || {
            loop {
                let mut signal = 0;
                // SAFETY: `set` is an initialised signal set and `signal` a valid int to write;
                // sigwait blocks this thread only.
                if unsafe { libc::sigwait(&set, &mut signal) } == 0 {
                    sdf_vao::output::remove_temporaries();
                    eprintln!("interrupted: removed the files being written");
                    std::process::exit(128 + signal);
                }
            }
        });
    }
}
