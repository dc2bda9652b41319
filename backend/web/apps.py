from django.apps import AppConfig


class WebConfig(AppConfig):
    name = "web"
    verbose_name = "Buyo-fu Archive web front end"
