"""The web front end: Django serves the pages; the ES modules in frontend/ talk to the API."""
