from django.contrib import admin

from archive.models import Capture, Primitive, SegmentationRun, Tag

admin.site.register(Capture)
admin.site.register(SegmentationRun)
admin.site.register(Primitive)
admin.site.register(Tag)
