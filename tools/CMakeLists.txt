# tools: filled by later issues
