//! The `flpec` command line (placeholder; see issue 5).
fn main() {
    eprintln!("flpec: not built yet");
    std::process::exit(1);
}
