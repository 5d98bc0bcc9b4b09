//! The tool's stdout: `outln!` is `println!` that a closed pipe ends quietly
//! (status 141, so `rotor-rig modes | head -3` works) and a full device
//! turns into an error message, instead of a panic. See
//! `ros2_glue::console`.

/// `println!` for results; evaluates to `Result<(), String>`.
macro_rules! outln {
    ($($arg:tt)*) => {
        ros2_glue::console::print_or_exit(format_args!("{}\n", format_args!($($arg)*)))
            .map_err(|e| e.to_string())
    };
}

/// `eprintln!` for notes (where a file was written); a stderr that cannot
/// be written is ignored rather than a panic.
macro_rules! errln {
    ($($arg:tt)*) => {
        ros2_glue::console::eprint_line(format_args!($($arg)*))
    };
}
