# hal: filled by later issues
