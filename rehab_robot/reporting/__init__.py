"""The session report behind `rehab-robot report`: bag → series (session_data), metrics (analysis), figures."""
