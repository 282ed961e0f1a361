"""Messages, topics, services, actions, clocks and transports."""
