# CLI end-to-end tests (added with the CLI)
