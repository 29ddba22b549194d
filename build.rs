//! Rebuild when embedded files change: the dashboard (`web/`, embedded by include_dir)
//! and the migrations (embedded by `sqlx::migrate!`).
fn main() {
    println!("cargo:rerun-if-changed=web");
    println!("cargo:rerun-if-changed=migrations");
    println!("cargo:rerun-if-changed=openapi");
}
