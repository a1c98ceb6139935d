//! placeholder
pub fn serve_stdio() -> Result<(), String> {
    Ok(())
}
