# platform: filled by later issues
