"""The live simulator (chapter §4): a local web page over the public API."""
